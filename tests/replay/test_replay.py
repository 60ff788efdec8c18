"""`genios replay` on the real deployment of sunfish: the engine, in dry run, on the logs' own clock."""
from __future__ import annotations

import hashlib
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from engine.cli import main
from tests.tests_paths import REPO_ROOT

CONFIG = REPO_ROOT / "config" / "replay-sunfish.yaml"
ABORT_WEEK = ("--from", "2022-01-14T00:00:00Z", "--to", "2022-01-17T00:00:00Z")


@pytest.fixture(scope="module")
def sunfish(shared_data) -> Path:
    return shared_data / "slocum" / "deployments" / "sunfish_2022_01-02"


def replay(capsys, *args) -> tuple[int, str, str]:
    code = main(["replay", "--config", str(CONFIG), *args])
    out = capsys.readouterr()
    return code, out.out, out.err


def digest(folder: Path) -> str:
    h = hashlib.sha256()
    for p in sorted(folder.rglob("*")):
        if p.is_file():
            h.update(p.name.encode() + p.read_bytes())
    return h.hexdigest()


def test_the_week_of_the_abort_replayed_in_dry_run(sunfish, capsys, tmp_path):
    before = digest(sunfish)
    code, out, _ = replay(capsys, "--logs", str(sunfish), *ABORT_WEEK, "--json", "--state-dir", str(tmp_path / "r"))
    assert code == 0
    result = json.loads(out)
    surfacings = result["surfacings"]
    assert len(surfacings) == 7 and digest(sunfish) == before               # the recording is never touched
    aborts = [(s["fix_time"], a) for s in surfacings for a in s["alerts"] if a["kind"] == "abort"
              and a["state"] == "raised"]
    [(fix_time, alert)] = aborts                                            # one, where ABORT HISTORY changed
    assert fix_time.startswith("2022-01-15T14:24") and "MS_ABORT_BEH_ERROR" in alert["text"]
    assert set(alert) == {"id", "kind", "glider", "time", "state", "text"}
    assert result["summary"]["alerts"]["abort"] == 1
    # dry run: plans made, checked and withheld, never uploaded; nothing in the replay's to-glider either
    decided = {s["decision"]["state"] for s in surfacings if s["decision"]}
    assert decided <= {"withheld", "refused", "superseded"} and "withheld" in decided
    assert not any((tmp_path / "r" / "dockserver" / "sunfish" / "to-glider").iterdir())
    flown = [s for s in surfacings if s["predicted"]]
    assert len(flown) >= 6
    for s in flown:
        assert s["flying"]["source"] in ("echo", "continued", "c_wpt", "genios") and s["flying"]["waypoints"]
        assert s["miss_m"] is not None and set(s["baselines"]) == {"straight", "persistence"}
    summary = result["summary"]
    assert summary["dive_pairs"] >= 5 and set(summary["baselines"]) == {"straight", "persistence", "floor"}
    assert summary["vehicle"]["line"].startswith("speed ")


def test_the_same_logs_give_the_same_answer_byte_for_byte(sunfish, capsys):
    runs = [replay(capsys, "--logs", str(sunfish), *ABORT_WEEK, "--json")[1] for _ in range(2)]
    assert runs[0] == runs[1] and runs[0]
    text = [replay(capsys, "--logs", str(sunfish), *ABORT_WEEK)[1] for _ in range(2)]
    assert text[0] == text[1] and "dive pairs: the engine's miss median" in text[0]


def test_the_report_of_a_replay_draws_predicted_against_actual(sunfish, capsys, tmp_path):
    code, _, err = replay(capsys, "--logs", str(sunfish), *ABORT_WEEK, "--out", str(tmp_path / "report"))
    assert code == 0
    written = {p.name for p in (tmp_path / "report").iterdir()}
    assert {"track.png", "track.kml", "surfacings.csv"} <= written
    csv = (tmp_path / "report" / "surfacings.csv").read_text()
    assert "predicted" in csv.splitlines()[0]


def _logs(tmp_path: Path, sunfish: Path, names: list[str]) -> Path:
    folder = tmp_path / "logs"
    folder.mkdir(exist_ok=True)
    for name in names:
        shutil.copyfile(sunfish / name, folder / name)
    return folder


FIRST = "sunfish_20220101T025020_network_net_0.log"
SECOND = "sunfish_20220101T094437_network_net_0.log"


@pytest.mark.parametrize("case, expect", [
    ("a folder that does not exist", "no such folder"),
    ("--from after --to", "is after --to"),
    ("two vehicles, no --glider", "say which with --glider"),
    ("an empty folder", "no SFMC dialog logs there"),
    ("a time that is not one", "--from: 'yesterday' is not an ISO 8601 time"),
    ("a time with no zone", "--to: time 2022-02-05T00:00:00 has no time zone (add Z for UTC)"),
    ("a date without a time", "--from: 2022-02-05 is a date: give the time too, e.g. 2022-02-05T00:00:00Z"),
    ("a glider not configured", "no glider named 'unit_1033' to replay"),
])
def test_bad_input_is_one_line_and_exit_2(sunfish, dialog_logs, capsys, tmp_path, case, expect):
    folder = _logs(tmp_path, sunfish, [FIRST])
    args = {"a folder that does not exist": ["--logs", str(tmp_path / "nowhere")],
            "--from after --to": ["--logs", str(folder), "--from", "2022-02-01T00:00:00Z", "--to",
                                  "2022-01-01T00:00:00Z"],
            "an empty folder": ["--logs", str(tmp_path / "empty")],
            "a time that is not one": ["--logs", str(folder), "--from", "yesterday"],
            "a time with no zone": ["--logs", str(folder), "--to", "2022-02-05T00:00:00"],
            "a date without a time": ["--logs", str(folder), "--from", "2022-02-05"]}.get(case)
    if case == "an empty folder":
        (tmp_path / "empty").mkdir()
    if case in ("two vehicles, no --glider", "a glider not configured"):
        shutil.copyfile(dialog_logs / "unit_1033_20250126T072155_network_net_0.log",
                        folder / "unit_1033_20250126T072155_network_net_0.log")
        args = ["--logs", str(folder)] + (["--glider", "unit_1033"] if case == "a glider not configured" else [])
    code, out, err = replay(capsys, *args)
    assert code == 2 and expect in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err + out


def test_other_files_are_left_out_with_a_warning_and_logs_without_a_fix_say_so(sunfish, capsys, tmp_path):
    folder = _logs(tmp_path, sunfish, [FIRST, SECOND])
    (folder / "notes.txt").write_text("pilot's notes\n")
    (folder / "sunfish_20220101T120000_network_net_0.log").write_text("Connection Event: Carrier Detect found.\n")
    code, out, err = replay(capsys, "--logs", str(folder), "--json")
    assert code == 0 and "notes.txt: not an SFMC dialog log" in err and "Traceback" not in err
    assert len(json.loads(out)["surfacings"]) == 2
    nothing = tmp_path / "nothing"
    nothing.mkdir()
    (nothing / "sunfish_20220101T120000_network_net_0.log").write_text("Connection Event: Carrier Detect found.\n")
    code, out, err = replay(capsys, "--logs", str(nothing))
    assert code == 0 and "no surfacing in the 1 logs" in err


def test_the_installed_command_runs_a_replay(sunfish, tmp_path):
    folder = _logs(tmp_path, sunfish, [FIRST, SECOND])
    done = subprocess.run([sys.executable, "-m", "engine.cli", "replay", "--config", str(CONFIG), "--logs",
                           str(folder), "--json"], capture_output=True, text=True, timeout=120, cwd=REPO_ROOT)
    assert done.returncode == 0, done.stderr
    assert [s["fix_time"][:16] for s in json.loads(done.stdout)["surfacings"]] == ["2022-01-01T02:49",
                                                                                   "2022-01-01T09:42"]
