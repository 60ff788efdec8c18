"""Garbled dialogs, fed to the real engine: never an internal error, and whatever goes to the glider is sound.

The parser alone is fuzzed in tests/slocum; here its output goes on through the whole cycle
(plausibility, planning, the safety check, the gate, the upload), as Iridium noise would send
it. Each example is a real unit_1033 log (relived) with lines garbled, dropped, repeated, cut
short or replaced, in a fresh dockserver folder. Whatever happens: the cycle reports no internal
error, and a goto file in to-glider parses back, passes the safety rules against the fix it was
made from, and that fix is one the engine trusted.
"""
from __future__ import annotations

import random
from pathlib import Path

from hypothesis import HealthCheck, event, given, settings, strategies as st

from engine.config import load_config
from engine.journal.store import Journal
from engine.run.loop import Engine
from engine.checks.safety import check_goto_text
from engine.slocum.goto import GOTO_FILE_NAME
from tests.engine.conftest import REAL_LOG, Site

GARBAGE = [b"", b"\x00\x00\x00", b"GPS Location:  9999.999 N 99999.999 E measured 1e+308 secs ago",
           b"Curr Time: Sun Feb 30 99:99:99 2025 MT: -1", b"Vehicle Name: unit_0999", b"   sensor:m_water_vx(m/s)=nan 1 secs ago",
           b"DR  Location:  6127.509 N   228.117 E measured     61.194 secs ago", b"\xff\xfe garbled \x1b[2J",
           b"GPS Location:  0000.000 N 0000.000 E measured 1.0 secs ago", b"Waypoint: (6115.0000,245.0000) Range: -1m"]


def mutate(data: bytes, seed: int, edits: int) -> bytes:
    rng = random.Random(seed)
    lines = data.split(b"\n")
    for _ in range(edits):
        k = rng.randrange(len(lines))
        what = rng.randrange(6)
        if what == 0:                                  # a byte garbled
            line = bytearray(lines[k])
            if line:
                line[rng.randrange(len(line))] = rng.randrange(256)
            lines[k] = bytes(line)
        elif what == 1:
            del lines[k]
        elif what == 2:
            lines.insert(k, lines[k])
        elif what == 3:
            lines[k] = lines[k][: rng.randrange(len(lines[k]) + 1)]
        elif what == 4:
            lines.insert(k, rng.choice(GARBAGE))
        else:
            lines[k] = rng.choice(GARBAGE)
        if not lines:
            lines = [b""]
    out = b"\n".join(lines)
    return out[: rng.randrange(len(out) + 1)] if rng.random() < 0.2 else out


@settings(max_examples=40, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), edits=st.integers(1, 40))
def test_a_garbled_dialog_through_the_engine_is_never_an_internal_error_nor_an_unsound_upload(
        dialog_logs, tmp_path_factory, seed, edits):
    site = Site(tmp_path_factory.mktemp("fuzz"))
    site.write_config(mode="autonomous")
    source = dialog_logs / REAL_LOG
    target = site.drop_log(source)
    target.write_bytes(mutate(target.read_bytes(), seed, edits))
    config = load_config(site.config)
    engine = Engine(config).open()
    try:
        for _ in range(2):
            [report] = engine.run_once()
            assert report.error is None or not report.error.startswith("internal error"), report.error
    finally:
        engine.close()
    goto = site.goto
    event("uploaded" if goto.exists() else "nothing uploaded")
    if not goto.exists():
        return
    journal = Journal(site.state / "journal.sqlite", readonly=True)
    try:
        [plan] = [p for p in journal.plans(site.glider) if p.state in ("verified", "delivered")]
        made_from = journal.surfacing(plan.surfacing_id)
        assert made_from.rejected is None                 # planned only from a fix the engine trusted
        verdict = check_goto_text(goto.read_text(), last_fix=(made_from.lat, made_from.lon),
                                  rules=config.gliders[0].safety, source=GOTO_FILE_NAME)
        assert verdict.problems == (), verdict.problems
    finally:
        journal.close()
