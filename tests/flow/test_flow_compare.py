"""`genios flow compare`: the glider's current beside the forecast and GliADCIRC, per surfacing, as a pilot runs it.

A day of the Gray's Reef mooring (in its analytic shelf flow, forecast perfectly) is
flown by `genios simulate` (the real engine writing the real journal); the command is
run on its state folder with the flown config and with others that forecast differently (the journal is what the glider measured; the
config says what to compare it with). Numbers are checked against the field sampled
here along each dive, not against the module's own helpers.
"""
from __future__ import annotations

import csv
import io
import json
import math
import os
import subprocess
import sys
from datetime import timedelta
from pathlib import Path

import numpy as np
import pytest
import yaml

from engine.config import load_config
from engine.journal.store import Journal
from engine.utc import parse_utc, utc_iso
from tests.flow.fast_current import SHELF, SHELF_TIDE, mooring_config, mooring_in_a_faster_current
from tests.flow.forecast_files import box_mesh, write_cycle
from tests_paths import REPO_ROOT

SURFACE_S = 12 * 60.0          # the mooring's surface_time_min
COAST = math.radians(30)       # its coast_angle_deg


def genios(*args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(REPO_ROOT), "GENIOS_DEBUG": ""}
    return subprocess.run([sys.executable, "-m", "engine.cli", *args], capture_output=True, text=True,
                          cwd=REPO_ROOT, env=env, timeout=300)


def write(path: Path, config: dict) -> Path:
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    return path


def fly(tmp: Path, config: Path, hours: float = 24) -> Path:
    run = tmp / "run"
    done = genios("simulate", "--config", str(config), "--hours", str(hours), "--state-dir", str(run))
    assert done.returncode == 0, done.stderr
    return run


def compare(config: Path, run: Path, *more: str) -> subprocess.CompletedProcess:
    done = genios("flow", "compare", "--config", str(config), "--state-dir", str(run), *more)
    assert done.returncode == 0 and "Traceback" not in done.stderr, done.stderr
    return done


def as_json(config: Path, run: Path, *more: str) -> dict:
    return json.loads(compare(config, run, "--json", *more).stdout)


@pytest.fixture(scope="module")
def flown(tmp_path_factory) -> tuple[Path, Path]:
    """24 h of the mooring with a perfect forecast: its config and the state folder `genios simulate` kept.

    On the twin: a perfect forecast then agrees with the glider's estimate to a centimetre per
    second; the imperfect glider's estimate also holds its compass error (about 0.014 m/s).
    """
    tmp = tmp_path_factory.mktemp("mooring")
    config = mooring_config(tmp, SHELF, SHELF, twin=True)
    return config, fly(tmp, config)


@pytest.fixture(scope="module")
def day(flown) -> Path:
    """The flown day's state folder (judged with other configs)."""
    return flown[1]


@pytest.fixture(scope="module")
def strong(tmp_path_factory) -> tuple[Path, Path]:
    """A day in the shelf's flow plus 0.2 m/s toward 30 degrees (forecast and truth alike): about 0.3 m/s in all."""
    tmp = tmp_path_factory.mktemp("strong")
    config = mooring_in_a_faster_current(tmp, 0.2)
    return config, fly(tmp, config)


def other_forecast(tmp: Path, name: str, flow: dict) -> Path:
    """The mooring's glider, judged against another forecast (the journal stays what it measured)."""
    return mooring_config(tmp, flow, None, name)


def tide_only() -> dict:
    """The shelf forecast without its 0.1 m/s along-shore residual: a wrong forecast, the normal case."""
    return SHELF_TIDE


def journal(run: Path) -> Journal:
    return Journal(run / "state" / "journal.sqlite", readonly=True)


def fixes_and_estimates(run: Path):
    j = journal(run)
    try:
        return j.surfacings("usf-sam", rejected=False), {e["surfacing_id"]: e for e in j.flow_estimates("usf-sam",
                                                                                                        "glider")}
    finally:
        j.close()


def sampled_dive_mean(flow, before, after) -> tuple[float, float]:
    """The field along the straight line fix to fix, over the dive's hours (surface time first), averaged here."""
    f = np.linspace(0.0, 1.0, 24)
    t0, t1 = before.fix_time.timestamp() + SURFACE_S, after.fix_time.timestamp()
    s = flow.velocity(before.lat + f * (after.lat - before.lat), before.lon + f * (after.lon - before.lon),
                      t0 + f * (t1 - t0))
    assert (s.status == 0).all()
    return float(np.mean(s.u)), float(np.mean(s.v))


def along_cross(u: float, v: float) -> tuple[float, float]:
    return u * math.sin(COAST) + v * math.cos(COAST), u * math.cos(COAST) - v * math.sin(COAST)


def test_one_row_per_surfacing_with_the_forecast_averaged_over_the_same_dive(flown):
    config, day = flown
    out = as_json(config, day)
    fixes, estimates = fixes_and_estimates(day)
    assert set(out) >= {"rows", "forecast", "summary"}
    assert [r["time"] for r in out["rows"]] == [utc_iso(s.fix_time) for s in fixes] and len(fixes) == 6
    first = out["rows"][0]
    assert first["glider"] is None and first["adcirc"]["u"] is None and first["adcirc"]["status"] == "no_dive"
    assert out["labels"]["adcirc"] == "engine forecast (tide + uniform)"
    flow = load_config(config).gliders[0].flow
    for before, after, row in zip(fixes, fixes[1:], out["rows"][1:]):
        u, v = sampled_dive_mean(flow, before, after)
        assert (row["adcirc"]["u"], row["adcirc"]["v"]) == pytest.approx((u, v), abs=1e-4)
        assert (row["adcirc"]["along"], row["adcirc"]["cross"]) == pytest.approx(along_cross(u, v), abs=1e-4)
        e = estimates[after.id]
        assert (row["glider"]["u"], row["glider"]["v"]) == pytest.approx((e["u_mps"], e["v_mps"]), abs=1e-4)
        assert (row["glider"]["along"], row["glider"]["cross"]) == pytest.approx(
            along_cross(e["u_mps"], e["v_mps"]), abs=1e-4)
        # A perfect forecast, compared like with like, agrees with what the glider measured.
        assert math.hypot(row["glider"]["u"] - u, row["glider"]["v"] - v) < 0.02
        assert row["warning"] is False


def test_the_next_12_h_start_at_the_last_fix_along_the_plan_made_from_it(flown):
    config, day = flown
    out = as_json(config, day)
    fixes, _ = fixes_and_estimates(day)
    last = fixes[-1]
    ahead = out["forecast"]
    assert [p["time"] for p in ahead] == [utc_iso(last.fix_time + timedelta(minutes=30 * k)) for k in range(25)]
    assert (ahead[0]["lat"], ahead[0]["lon"]) == pytest.approx((last.lat, last.lon), abs=1e-6)
    assert out["forecast_from"].startswith("along plan ") and all(p["gliadcirc"]["u"] is not None for p in ahead)
    j = journal(day)
    try:
        legs = j.plan_for_surfacing(last.id).details["legs"]
    finally:
        j.close()
    t_end = parse_utc(ahead[-1]["time"]).timestamp()
    leg = next(leg for leg in legs if leg["start_time_s"] <= t_end <= leg["end_time_s"])
    f = (t_end - leg["start_time_s"]) / (leg["end_time_s"] - leg["start_time_s"])
    expected = [a + f * (b - a) for a, b in zip(leg["start"], leg["end"])]
    assert (ahead[-1]["lat"], ahead[-1]["lon"]) == pytest.approx(expected, abs=1e-6)


def test_against_a_forecast_missing_the_residual_gliadcirc_has_the_smaller_dive_error(day, tmp_path):
    config = other_forecast(tmp_path, "tide-only", tide_only())
    out = as_json(config, day)
    s = out["summary"]
    assert s["dives_compared"] == 5
    forecast_error, gliadcirc_error = s["mean_error_mps"]["adcirc"]["speed"], s["mean_error_mps"]["gliadcirc"]["speed"]
    # The missing 0.1 m/s toward 30 degrees is what the forecast gets wrong on every dive ...
    assert forecast_error == pytest.approx(0.1, abs=0.02)
    assert s["mean_error_mps"]["adcirc"]["along"] == pytest.approx(0.1, abs=0.02)
    # ... and GliADCIRC learns it from the glider after the first dive.
    assert gliadcirc_error < 0.6 * forecast_error
    rows = out["rows"]
    # A prediction, never a hindcast: over the first dive it knew no estimate (not even the one ending it).
    assert (rows[1]["gliadcirc"]["u"], rows[1]["gliadcirc"]["v"]) == pytest.approx(
        (rows[1]["adcirc"]["u"], rows[1]["adcirc"]["v"]), abs=1e-5)
    assert math.hypot(rows[2]["gliadcirc"]["u"] - rows[2]["adcirc"]["u"],
                      rows[2]["gliadcirc"]["v"] - rows[2]["adcirc"]["v"]) > 0.05
    mean = np.mean([math.hypot(r["glider"]["u"] - r["gliadcirc"]["u"], r["glider"]["v"] - r["gliadcirc"]["v"])
                    for r in rows[1:]])
    assert gliadcirc_error == pytest.approx(mean, abs=1e-4)
    # The table's summary line says the same numbers.
    table = compare(config, day).stdout
    assert f"mean |glider - forecast| {forecast_error:.3f} m/s" in table
    assert f"mean |glider - GliADCIRC| {gliadcirc_error:.3f} m/s" in table


def test_when_the_flow_is_gliadcirc_its_model_is_the_forecast_column(day, tmp_path):
    over = as_json(other_forecast(tmp_path, "tide-only", tide_only()), day)
    gli = as_json(other_forecast(tmp_path, "gliadcirc", {"type": "gliadcirc", "model": tide_only()}), day)
    assert gli["labels"] == {"adcirc": "engine forecast (tide)", "gliadcirc": "GliADCIRC over engine forecast (tide)"}
    assert [r["adcirc"] for r in gli["rows"]] == [r["adcirc"] for r in over["rows"]]
    assert [r["gliadcirc"] for r in gli["rows"]] == [r["gliadcirc"] for r in over["rows"]]
    assert gli["rows"][-1]["gliadcirc"] != gli["rows"][-1]["adcirc"]


def test_a_surfacing_where_glider_and_prediction_are_both_fast_is_flagged(strong):
    config, run = strong
    out = as_json(config, run)
    rows = [r for r in out["rows"] if r["glider"] is not None]
    assert rows
    for r in out["rows"]:
        fast = (r["glider"] is not None and math.hypot(r["glider"]["u"], r["glider"]["v"]) > 0.3
                and math.hypot(r["gliadcirc"]["u"], r["gliadcirc"]["v"]) > 0.3)
        assert r["warning"] is fast
    # About 0.3 m/s: some dives are flagged, not all.
    assert 0 < sum(r["warning"] for r in out["rows"]) == out["summary"]["warnings"] < len(rows)
    table = compare(config, run).stdout.splitlines()
    flagged = [line for line in table if line.startswith("! ") and "both fast" in line]
    assert len(flagged) == out["summary"]["warnings"]
    # The threshold is the pilot's: at 0.6 m/s nothing here is flagged.
    c = yaml.safe_load(config.read_text())
    c["gliders"][0]["flow_warning_mps"] = 0.6
    calm = as_json(write(config.parent / "calm.yaml", c), run)
    assert calm["warning_mps"] == 0.6 and calm["summary"]["warnings"] == 0
    assert not any(r["warning"] for r in calm["rows"])


def test_csv_has_a_line_per_surfacing_then_the_forecast(flown):
    config, day = flown
    text = compare(config, day, "--csv").stdout
    table = list(csv.DictReader(io.StringIO(text)))
    assert text.splitlines()[0] == (
        "glider,kind,time_utc,surfacing_id,lat,lon,"
        "glider_u_mps,glider_v_mps,glider_along_mps,glider_cross_mps,glider_status,"
        "adcirc_u_mps,adcirc_v_mps,adcirc_along_mps,adcirc_cross_mps,adcirc_status,"
        "gliadcirc_u_mps,gliadcirc_v_mps,gliadcirc_along_mps,gliadcirc_cross_mps,gliadcirc_status,warning,why")
    out = as_json(config, day)
    assert [r["kind"] for r in table] == ["surfacing"] * len(out["rows"]) + ["forecast"] * len(out["forecast"])
    first, second = table[0], table[1]
    assert first["glider_status"] == "missing" and first["adcirc_u_mps"] == "" and "first fix" in first["why"]
    assert float(second["adcirc_along_mps"]) == pytest.approx(out["rows"][1]["adcirc"]["along"], abs=1e-4)


def test_a_forecast_with_no_value_over_a_dive_is_null_and_says_why(day, tmp_path):
    """An ADCIRC forecast of the first 12 h only: the later dives are outside its time span."""
    start = parse_utc("2023-03-10T00:00:00Z")
    path = write_cycle(tmp_path / "fort.64.nc", box_mesh(31.4, -80.6), start, 12, 0.1, 0.05, step_s=3600.0)
    config = other_forecast(tmp_path, "adcirc", {"type": "adcirc", "files": [str(path)]})
    out = as_json(config, day)
    assert out["labels"] == {"adcirc": "ADCIRC", "gliadcirc": "GliADCIRC"}
    end = start + timedelta(hours=12)
    for r in out["rows"][1:]:
        if parse_utc(r["time"]) <= end:
            assert r["adcirc"]["u"] == pytest.approx(0.1, abs=1e-4) and r["adcirc"]["status"] == "ok"
        else:
            assert r["adcirc"]["u"] is None and r["adcirc"]["along"] is None
            assert r["adcirc"]["status"] == "out_of_time"
            assert "valid 2023-03-10T00:00:00Z to 2023-03-10T12:00:00Z" in r["adcirc"]["why"]
    assert any(r["adcirc"]["u"] is None for r in out["rows"][1:]) and all(
        p["gliadcirc"]["status"] == "out_of_time" for p in out["forecast"])
    table = compare(config, day).stdout
    assert "outside the forecast's time span" in table


def test_several_gliders_one_table_each_and_one_without_surfacings(day, tmp_path):
    c = yaml.safe_load(other_forecast(tmp_path, "x", tide_only()).read_text())
    other = dict(c["gliders"][0], name="usf-bass")
    c["gliders"].append(other)
    config = write(tmp_path / "two.yaml", c)
    both = as_json(config, day)
    assert [g["glider"] for g in both["gliders"]] == ["usf-sam", "usf-bass"]
    assert both["gliders"][1]["rows"] == [] and both["gliders"][1]["forecast"] == []
    assert both["gliders"][1]["summary"]["dives_compared"] == 0
    one = as_json(config, day, "--glider", "usf-bass")
    assert one["glider"] == "usf-bass" and one["rows"] == []
    table = compare(config, day).stdout
    assert table.count("depth-averaged current over each dive") == 2
    assert "usf-bass" in table and "no surfacing in the journal yet: nothing to compare" in table


def test_the_report_draws_the_same_comparison_with_the_flagged_surfacings_ringed(strong, tmp_path):
    config, run = strong
    out = as_json(config, run)
    drawn = genios("report", "--config", str(config), "--state-dir", str(run), "--out", str(tmp_path / "report"))
    assert drawn.returncode == 0, drawn.stderr
    assert (tmp_path / "report" / "flow.png").stat().st_size > 10_000
    table = list(csv.DictReader((tmp_path / "report" / "flow.csv").open()))
    ringed = [r["time_utc"] for r in table if r["series"] == "warned"]
    assert ringed == [r["time"] for r in out["rows"] if r["warning"]]
    dives = {r["time_utc"]: r for r in table if r["source"] == "gliadcirc" and r["series"] == "at surfacings"}
    for r in out["rows"][1:]:
        assert float(dives[r["time"]]["along_shore_mps"]) == pytest.approx(r["gliadcirc"]["along"], abs=1e-4)
