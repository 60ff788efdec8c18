"""The shipped example off Norway (config/sim-norway-vestfjorden.yaml), flown briefly: the simulated glider's
true ocean is the Nordic-4km ROMS file, the engine plans with GliADCIRC over that file a day late and missing a
residual."""
from __future__ import annotations

import yaml

from engine.config import load_config
from engine.flow.spec import flow_from_spec
from engine.journal.store import Journal
from engine.simulate.virtual import simulate
from engine.utc import parse_utc
from tests.tests_paths import CONFIG_DIR

NORDIC = "ocean3d/opendrift_Nordic_subset.nc"
EXAMPLE = CONFIG_DIR / "sim-norway-vestfjorden.yaml"


def shipped_config(shared_data, tmp_path):
    """The shipped file, its ocean model read from wherever the shared data is (GENIOS_SHARED_DATA)."""
    text = EXAMPLE.read_text().replace("../../shared/data/" + NORDIC, str(shared_data / NORDIC))
    data = yaml.safe_load(text)
    data["state_dir"] = str(tmp_path / "state")
    data["gliders"][0]["dockserver"]["path"] = str(tmp_path / "dockserver")
    path = tmp_path / EXAMPLE.name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return load_config(path)


def test_the_norway_example_flies_gliadcirc_over_a_late_forecast_of_the_nordic_model(shared_data, tmp_path):
    config = shipped_config(shared_data, tmp_path)
    [run] = simulate(config, 7.0, tmp_path / "run")
    fixes = run.surfacings
    assert len(fixes) >= 3 and len(run.uploads) >= len(fixes) - 1 - len(run.missed_calls)
    # The glider reports the current it felt, the Nordic model averaged over its yos (0-100 m), give or take its
    # compass error (3 deg, ~0.01 m/s here) and its own dead-reckoning drift.
    truth = flow_from_spec({"type": "ocean_model", "files": [str(shared_data / NORDIC)], "depth_m": [0, 100]})
    dove = [(a, b) for a, b in zip(fixes, fixes[1:]) if b["water_vx"] is not None]
    assert dove
    for a, b in dove:
        mid_t = 0.5 * (parse_utc(a["time"]).timestamp() + parse_utc(b["time"]).timestamp())
        s = truth.velocity(0.5 * (a["lat"] + b["lat"]), 0.5 * (a["lon"] + b["lon"]), mid_t)
        assert abs(b["water_vx"] - float(s.u)) < 0.025 and abs(b["water_vy"] - float(s.v)) < 0.025
    # Every plan was made on GliADCIRC over the file a day late, none refused; it stays near its line.
    journal = Journal(tmp_path / "run" / "state" / "journal.sqlite", create=False, readonly=True)
    try:
        plans = journal.plans("usf-sam")
    finally:
        journal.close()
    assert plans and all(p.state != "refused" for p in plans)
    for p in plans:
        source = p.details["forecast"]["source"]
        assert "opendrift_Nordic_subset.nc" in source and "24 h late" in source and "gliadcirc" in p.details
    assert run.cross_track_rms_m is not None and run.cross_track_rms_m < 1000
