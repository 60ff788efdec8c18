"""`genios log parse`: the pilot's table, the JSON, and refusing unreadable files."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from engine.cli import main

FIRST = "unit_1033_20250126T072155_network_net_0.log"
SECOND = "unit_1033_20250126T115841_network_net_0.log"


def test_json_on_the_real_logs(dialog_logs, capsys):
    assert main(["log", "parse", "--json", str(dialog_logs / SECOND), str(dialog_logs / FIRST)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["warnings"] == []
    first, second = out["surfacings"]                       # in fix-time order
    # GPS Location: 6127.509 N 228.117 E, Curr Time 07:21:40 minus 40.692 s
    assert first["fix_time"] in ("2025-01-26T07:20:59.308000Z", "2025-01-26T07:20:59.308000+00:00")
    assert (first["lat"], first["lon"]) == pytest.approx((61.458483, 2.468617), abs=1e-6)
    assert (first["dialogs"], second["dialogs"]) == (3, 5)
    assert first["log_file"] == FIRST and first["vehicle"] == "unit_1033"
    assert first["mission_num"] == "unit_1033-2025-022-0-33 (0103.0033)"
    assert first["sensors"]["m_water_vx"]["value"] == -0.009871313501054
    assert first["sensors"]["c_wpt_lat"] == {"value": pytest.approx(61.25), "unit": "lat",
                                             "age_s": 53549.9}
    assert first["waypoint"]["range_m"] == 27673 and first["waypoint"]["bearing_deg"] == 149
    assert first["connection_start"] == "2025-01-26T07:21:55Z"
    assert (second["lat"], second["lon"]) == pytest.approx((61 + 24.806 / 60, 2 + 31.474 / 60))
    assert [f["name"] for f in out["files_sent"]] == [
        "01030033.tcd", "01030032.tcd", "01030033.scd", "01030032.scd"]
    assert out["mafiles_reread"] == []


def test_the_table_shows_the_fix_in_degrees_and_ddmm(dialog_logs, capsys):
    assert main(["log", "parse", str(dialog_logs / FIRST)]) == 0
    captured = capsys.readouterr()
    header, row = captured.out.splitlines()[:2]
    assert header.split()[:4] == ["FIX", "TIME", "(UTC)", "VEHICLE"]
    cells = row.split()
    assert cells[:3] == ["2025-01-26", "07:20:59", "unit_1033"]
    assert cells[3:7] == ["61.45848", "2.46862", "6127.5090", "228.1170"]
    assert "ew33.mi" in cells
    # Depth-averaged current (-0.00987, -0.09325) m/s: 0.094 m/s toward 186 deg true.
    assert "0.094 m/s 186T" in row
    assert "27673 m 149T" in row and "15.03 V" in row
    assert captured.err == ""


def test_warnings_go_to_stderr_and_do_not_fail(tmp_path, capsys):
    log = tmp_path / "usf-sam_20230313T140530_network_net_0.log"
    log.write_bytes(b"Vehicle Name: usf-sam\r\nCurr Time: Mon Mar 13 14:05:09 2023 MT: 5\r\n"
                    b"GPS Location:  3175.000 N -8008.000 E measured 30.5 secs ago\r\n")
    assert main(["log", "parse", str(log)]) == 0
    captured = capsys.readouterr()
    assert "(no surfacing found)" in captured.out
    [line] = captured.err.splitlines()
    assert f"{log.name}:3:" in line and "minutes" in line


def test_a_missing_file_is_one_line_and_exit_2(tmp_path, capsys):
    missing = tmp_path / "nope.log"
    assert main(["log", "parse", str(missing)]) == 2
    captured = capsys.readouterr()
    [line] = captured.err.splitlines()
    assert str(missing) in line and line.startswith("genios log:")
    assert captured.out == ""


def test_the_installed_command(dialog_logs):
    done = subprocess.run([sys.executable, "-m", "engine.cli", "log", "parse", "--json",
                           str(dialog_logs / SECOND)], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    [s] = json.loads(done.stdout)["surfacings"]
    assert s["dialogs"] == 5 and s["waypoint"]["range_m"] == 21840


SUNFISH = "sunfish_20220101T145107_network_net_0.log"


def test_what_the_glider_loaded_and_what_sfmc_sent_it(shared_data, capsys):
    log = shared_data / "slocum" / "deployments" / "sunfish_2022_01-02" / SUNFISH
    assert main(["log", "parse", "--json", str(log)]) == 0
    out = json.loads(capsys.readouterr().out)
    [loaded] = out["goto_loaded"]
    assert (loaded["file_name"], loaded["complete"], loaded["initial_wpt"]) == ("goto_l20.ma", True, 0)
    assert loaded["b_args"]["list_when_wpt_dist"] == {"value": 5000, "unit": "m"}
    assert [(w["lat"], w["lon"]) for w in loaded["waypoints"]][0] == pytest.approx((50 + 35.76 / 60, -(46 + 47.95 / 60)))
    assert (loaded["log_file"], loaded["line"]) == (SUNFISH, 194)
    [sent] = out["transfers"]
    assert (sent["name"], sent["sent"], sent["archived_as"], sent["archived_at"]) == (
        "goto_l20.ma", True, "20220101T145129_goto_l20.ma", "2022-01-01T14:51:29Z")
    assert loaded["fix"] == sent["fix"] and loaded["fix"]["fix_time"] == out["surfacings"][0]["fix_time"]

    assert main(["log", "parse", str(log)]) == 0
    table = capsys.readouterr().out
    assert (f"  goto_l20.ma  Sent, archived as 20220101T145129_goto_l20.ma  ({SUNFISH}:50)\n") in table
    assert ("  after 2022-01-01 14:47:29  goto_l20.ma (goto_list_6): 4 waypoints, first #0 (CLOSEST), "
            f"num_legs_to_run -2, list_when_wpt_dist 5000 m  ({SUNFISH}:194)\n") in table
