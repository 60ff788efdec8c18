"""`genios sim run`: a dockserver tree whose logs read back as the surfacings it printed."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from engine.cli import main
from engine.slocum.dialog import parse_log_files
from engine.slocum.goto import format_goto, make_goto

SHIPPED = Path(__file__).resolve().parents[2] / "config" / "sim-grays-reef-mooring.yaml"


def test_sim_run_json_matches_the_logs_and_honours_a_hand_placed_goto(tmp_path, capsys):
    ds = tmp_path / "ds"
    (ds / "usf-sam" / "to-glider").mkdir(parents=True)
    (ds / "usf-sam" / "to-glider" / "goto_l10.ma").write_text(format_goto(make_goto([(31.1667, -80.0)])))
    assert main(["sim", "run", "--config", str(SHIPPED), "--hours", "12", "--dockserver", str(ds), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    rows = out["surfacings"]
    assert len(rows) == 3 and out["wall_s"] >= 0
    parsed = parse_log_files(sorted((ds / "usf-sam" / "logs").glob("*.log")))
    assert len(parsed.surfacings) == 3
    for row, s in zip(rows, parsed.surfacings):
        assert s.fix_time.strftime("%Y-%m-%dT%H:%M:%SZ") == row["time"]
        assert s.lat == pytest.approx(row["lat"], abs=0.0005 / 60 + 1e-12)
        assert s.lon == pytest.approx(row["lon"], abs=0.0005 / 60 + 1e-12)
        if row["water_vx"] is not None:
            assert s.depth_averaged_current == pytest.approx((row["water_vx"], row["water_vy"]), abs=1e-12)
    assert rows[0]["water_vx"] is None and rows[1]["water_vx"] is not None
    archived = [p.name for p in (ds / "usf-sam" / "archive").iterdir()]
    assert len(archived) == 1 and archived[0].startswith("20230310T00") and archived[0].endswith("_goto_l10.ma")
    assert parsed.surfacings[-1].waypoint.lat == pytest.approx(31.1667, abs=1e-4 / 60)


def test_sim_run_table_and_refusals(tmp_path, capsys):
    ds = tmp_path / "ds"
    assert main(["sim", "run", "--config", str(SHIPPED), "--hours", "5", "--dockserver", str(ds)]) == 0
    out = capsys.readouterr().out
    assert "usf-sam" in out and "2 surfacing(s)" in out
    assert main(["sim", "run", "--config", str(SHIPPED), "--hours", "0", "--dockserver", str(ds)]) == 2
    bad = tmp_path / "bad.yaml"
    bad.write_text("simulation:\n  start_time: 2023-03-10T00:00:00Z\n  gliders: []\n")
    assert main(["sim", "run", "--config", str(bad), "--hours", "1", "--dockserver", str(ds)]) == 2
    assert f"{bad}:3: simulation.gliders: no glider configured" in capsys.readouterr().err


@pytest.mark.parametrize("option, value, words", [
    ("--hours", "inf", "--hours: 'inf' is not a finite number"),   # passed a "> 0" check and flew for ever
    ("--hours", "nan", "--hours: 'nan' is not a finite number"),
    ("--hours", "-1", "--hours: -1 must be more than 0"),
    ("--hours", "1e9", "--hours: 1e9 must be at most 8784"),       # would fill the disk with logs
    ("--speedup", "inf", "--speedup: 'inf' is not a finite number"),
])
def test_sim_run_refuses_numbers_it_could_never_finish(tmp_path, capsys, option, value, words):
    ds = tmp_path / "ds"
    args = {"--hours": "1", option: value}
    assert main(["sim", "run", "--config", str(SHIPPED), "--dockserver", str(ds),
                 *[x for kv in args.items() for x in kv]]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and words in err, err
    assert not ds.exists()


def test_speedup_runs_on_the_wall_clock(tmp_path, capsys):
    ds = tmp_path / "ds"
    # 20 simulated minutes at x 2400: half a second of wall time
    assert main(["sim", "run", "--config", str(SHIPPED), "--hours", "0.34", "--dockserver", str(ds),
                 "--speedup", "2400", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["surfacings"]) == 1


def test_sim_run_lists_the_calls_that_failed_and_they_left_no_log(tmp_path, capsys):
    from gsim_helpers import glider_spec

    cfg = tmp_path / "sim.yaml"
    spec = glider_spec(imperfections={"missed_surfacing_probability": 0.5})
    cfg.write_text(json.dumps({"simulation": {"seed": 1, "start_time": "2023-03-10T00:00:00Z", "gliders": [spec]}}))
    ds = tmp_path / "ds"
    assert main(["sim", "run", "--config", str(cfg), "--hours", "13", "--dockserver", str(ds), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    # seed 1: the calls of the second and fourth surfacings fail
    assert [r["time"] for r in out["missed_calls"]] == ["2023-03-10T04:13:10Z", "2023-03-10T12:38:30Z"]
    logs = sorted(p.name for p in (ds / "usf-sam" / "logs").glob("*.log"))
    assert [r["log_file"] for r in out["surfacings"]] == logs and len(logs) == 2
    assert main(["sim", "run", "--config", str(cfg), "--hours", "13", "--dockserver", str(tmp_path / "t")]) == 0
    assert "2 surfacing(s) and 2 whose call failed (no log) in 13 simulated hours" in capsys.readouterr().out
