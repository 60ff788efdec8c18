"""The Flow comparison pane, driven by Textual's pilot, on the snapshot a real engine builds after a day in a fast current.

The mooring's shelf flow plus 0.2 m/s toward 30 degrees (forecast and truth alike):
about 0.3 m/s, so some dives are faster than the warning threshold and some are not.
The engine flies the day on a virtual clock (engine.simulate.virtual), the control socket's
snapshot is built from its journal, and the real app shows it.
"""
from __future__ import annotations

from datetime import datetime, timezone

import pytest

from engine.config import load_config
from engine.control.snapshot import build_snapshot
from engine.flow.base import from_epoch_s
from engine.run.loop import Engine
from engine.simulate.virtual import prepare, simulate
from engine.utc import utc_iso
from genios_tui.app import GeniosApp
from tests.flow.fast_current import mooring_in_a_faster_current
from tests.tui.conftest import RecordedLink, screen_text

HOURS = 24.0


@pytest.fixture(scope="module")
def fast_day(tmp_path_factory) -> dict:
    tmp = tmp_path_factory.mktemp("fast-day")
    path = mooring_in_a_faster_current(tmp, 0.2)
    config = load_config(path)
    simulate(config, HOURS, tmp / "run")
    now = from_epoch_s(config.simulation.start_time_s + HOURS * 3600.0)
    return build_snapshot(prepare(config, tmp / "run"), now=now, clock_rate=240.0, engine_pid=4242)


def flow_pane_lines(text: str) -> list[str]:
    """The Flow comparison pane's inner lines: the right-hand box of the lower half of the screen."""
    lines = text.splitlines()
    top = next(i for i, line in enumerate(lines) if "Flow comparison" in line)
    start = lines[top].index("╭─ Flow comparison")
    out = []
    for line in lines[top + 1:]:
        if line[start:start + 1] != "│":
            break
        out.append(line[start + 1:].rstrip().rstrip("│").rstrip())
    return out


async def test_the_pane_lists_each_surfacing_and_marks_the_fast_ones(fast_day, messages):
    g = fast_day["gliders"][0]
    rows = g["flow_comparison"]["rows"]
    warned = [r for r in rows if r["warning"]]
    assert 0 < len(warned) < len([r for r in rows if r["glider"]])      # the day this test is about
    app = GeniosApp("/nonexistent", link_factory=RecordedLink([fast_day]), monotonic=lambda: 0.0)
    async with app.run_test(size=(120, 40), message_hook=messages) as pilot:
        await messages.until(pilot, lambda: app.snapshots_shown >= 1, "the snapshot on screen")
        text = screen_text(app)
    pane = flow_pane_lines(text)
    assert pane[0].split() == ["fix", "glider", "GliADCIRC", "forecast"]
    # GliADCIRC's next 12 h first, every 3 h, "!" where the prediction is fast.
    ahead = {p["time"]: p for p in g["flow_comparison"]["forecast"]}
    times = sorted(ahead)
    expected = [("!" if ahead[times[6 * k]]["fast"] else "") + f"+{3 * k}h" for k in (4, 3, 2, 1)]
    assert [line.split()[0] for line in pane[1:5]] == expected
    shown = {line[:7]: line for line in pane[5:]}
    for r in rows:
        time = r["time"][11:16] + "Z"
        mark = "!" if r["warning"] else " "
        line = shown[mark + time]          # the row is there, marked exactly when both are fast
        if r["glider"] is not None:
            along, cross = r["glider"]["along"], r["glider"]["cross"]
            assert line[7:].split()[:2] == [f"{along:+.2f}".replace("0.", "."), f"{cross:+.2f}".replace("0.", ".")]
    assert "! both > 0.3" in text


def test_the_snapshot_comparison_follows_each_new_surfacing(site, real_logs):
    """Two real unit_1033 surfacings, one engine cycle after each: the pane's rows are rebuilt, not kept."""
    site.write_config(mode="manual")
    engine = Engine(load_config(site.config)).open()
    try:
        site.drop_log(real_logs[0])
        engine.run_once()
        first = build_snapshot(engine.config, now=datetime.now(timezone.utc))["gliders"][0]["flow_comparison"]
        again = build_snapshot(engine.config, now=datetime.now(timezone.utc))["gliders"][0]["flow_comparison"]
        site.drop_log(real_logs[1])
        engine.run_once()
        second = build_snapshot(engine.config, now=datetime.now(timezone.utc))["gliders"][0]["flow_comparison"]
        j = engine.journal
        fixes = j.surfacings(engine.config.gliders[0].name, rejected=False)
    finally:
        engine.close()
    assert again == first and len(first["rows"]) == 1
    assert [r["time"] for r in second["rows"]] == [utc_iso(s.fix_time) for s in fixes] and len(fixes) == 2
    assert second["rows"][0]["adcirc"]["status"] == "no_dive"
