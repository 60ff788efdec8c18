"""`genios flow sample` and `genios flow demo`, and a simulated mission flown on the demo ADCIRC file."""
from __future__ import annotations

import json

import netCDF4
import numpy as np
import pytest
import yaml

from engine.cli import main
from engine.config import load_config
from engine.flow.adcirc import read_adcirc
from tests_paths import CONFIG_DIR

GUANABARA = "adcirc/guanabara_bay_remo/ADCIRC_BG_20190910_1t.nc"
MOORING = CONFIG_DIR / "sim-grays-reef-mooring.yaml"


def sample(capsys, *args):
    code = main(["flow", "sample", *args, "--json"])
    out = capsys.readouterr()
    return code, (json.loads(out.out) if code == 0 else out.err)


def test_sample_prints_stored_values_and_says_where_there_are_none(shared_data, capsys):
    path = shared_data / GUANABARA
    with netCDF4.Dataset(path) as ds:
        lon, lat, u, v = (float(ds["longitude"][100]), float(ds["latitude"][100]), float(ds["u"][1, 100]),
                          float(ds["v"][1, 100]))
    code, out = sample(capsys, "--model", str(path), "--at", f"{lon!r},{lat!r},2019-09-10T00:30:00Z",
                       "--at", "-43.2,-22.9,2019-09-10T00:10:00Z",        # on land (Rio)
                       "--at", f"{lon!r},{lat!r},2019-09-10T01:00:00Z")   # after the forecast's span
    assert code == 0
    assert out == {"samples": [
        {"lon": lon, "lat": lat, "time": "2019-09-10T00:30:00Z", "u": pytest.approx(u, abs=1e-12),
         "v": pytest.approx(v, abs=1e-12), "status": "ok"},
        {"lon": -43.2, "lat": -22.9, "time": "2019-09-10T00:10:00Z", "u": None, "v": None, "status": "outside"},
        {"lon": lon, "lat": lat, "time": "2019-09-10T01:00:00Z", "u": None, "v": None, "status": "out_of_time"},
    ]}


def test_sample_refuses_bad_files_and_points_in_one_line(shared_data, capsys):
    cartesian = shared_data / "adcirc/example30a_internal_overflow/fort.64.nc"
    for args, says in [
        (["--model", str(cartesian), "--at", "-72.5,40.7,2008-09-01T00:00:00Z"], "a Cartesian mesh"),
        (["--model", str(shared_data / "adcirc/shinnecock_inlet/fort.64.nc"),
          "--at", "-72.5,40.7,2008-09-01T00:00:00Z"], "no time records"),
        (["--model", str(shared_data / GUANABARA), "--at", "-43,-23,2019-09-10T00:10:00"], "no time zone"),
        (["--model", str(shared_data / GUANABARA), "--at", "-43,-95,2019-09-10T00:10:00Z"], "latitude -95"),
        (["--model", str(shared_data / "slocum/goto/glyder_goto_l00_good.ma"), "--at", "1,2,2019-09-10T00:10:00Z"],
         "not a readable netCDF file"),
    ]:
        code, err = sample(capsys, *args)
        lines = err.splitlines()
        assert code == 2 and len(lines) == 1 and says in lines[0] and "Traceback" not in err, err


def test_demo_writes_an_adcirc_file_that_matches_the_shelf_flow(tmp_path, capsys):
    out = tmp_path / "fort.64.nc"
    assert main(["flow", "demo", "--out", str(out), "--hours", "13", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["records"] == 27 and 2000 < info["nodes"] < 20000
    field = read_adcirc([out])
    truth = load_config(MOORING).simulation.gliders[0].flow
    rng = np.random.default_rng(9)
    lat, lon = rng.uniform(30.8, 31.9, 3000), rng.uniform(-80.9, -79.6, 3000)
    t = field.forecast.valid_from_s + rng.uniform(0, 13 * 3600, 3000)
    a, b = field.velocity(lat, lon, t), truth.velocity(lat, lon, t)
    assert np.all(a.status == 0)
    assert np.max(np.hypot(a.u - b.u, a.v - b.v)) < 0.003      # 30-minute records of a 12.4 h tide
    with netCDF4.Dataset(out) as ds:                            # the ADCIRC layout a real fort.64.nc has
        assert ds["element"].start_index == 1 and ds.ics == "2" and ds["u-vel"].dimensions == ("time", "node")
        assert ds["time"].units == "seconds since 2023-03-10 00:00:00 UTC"
    # finer at the coast: the triangles within 20 km of it are smaller than those beyond 80 km
    from engine.flow.demo_ocean import shelf_mesh
    mesh = shelf_mesh()
    near = mesh.offshore_km[mesh.triangles].mean(axis=1)
    edge = np.hypot(np.diff(mesh.lon[mesh.triangles][:, :2]), np.diff(mesh.lat[mesh.triangles][:, :2])).ravel()
    assert np.median(edge[near < 20]) < 0.4 * np.median(edge[near > 80])


@pytest.mark.slow
def test_simulate_flies_with_the_demo_adcirc_forecast_and_the_analytic_truth(tmp_path, capsys):
    demo = tmp_path / "fort.64.nc"
    assert main(["flow", "demo", "--out", str(demo), "--hours", "40"]) == 0
    doc = yaml.safe_load(MOORING.read_text())
    doc["state_dir"] = str(tmp_path / "state")
    doc["gliders"][0]["dockserver"]["path"] = str(tmp_path / "ds")
    doc["gliders"][0]["flow"] = {"type": "adcirc", "files": [str(demo)],
                                 "region": {"lat_min": 30.8, "lat_max": 31.8, "lon_min": -81.2, "lon_max": -79.6}}
    # the twin: the misses below measure the mesh's sampling of the truth, not the glider's own
    # errors (the imperfect glider's speed alone misses by 460 m a dive, 1 sigma)
    doc["simulation"]["gliders"][0].pop("imperfections")
    config = tmp_path / "adcirc.yaml"
    config.write_text(yaml.safe_dump(doc, sort_keys=False))
    capsys.readouterr()
    assert main(["simulate", "--config", str(config), "--hours", "16", "--json"]) == 0
    run = json.loads(capsys.readouterr().out)
    assert len(run["surfacings"]) >= 4 and len(run["uploads"]) == len(run["surfacings"])
    misses = [s["prediction_error_m"] for s in run["surfacings"] if s["prediction_error_m"] is not None]
    # the forecast is the truth sampled on a mesh: each surfacing lands near where it was predicted
    assert misses and max(misses) < 600
