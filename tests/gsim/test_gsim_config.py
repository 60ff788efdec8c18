"""The simulation: section: the shipped file loads, and every mistake names its setting."""
from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from gsim_helpers import glider_spec, sim_config
from engine.errors import ConfigError
from engine.gsim.config import load_sim_config, parse_simulation

REPO = Path(__file__).resolve().parents[2]
SHIPPED = REPO / "config" / "sim-grays-reef-mooring.yaml"


def test_shipped_grays_reef_configuration_loads():
    sim = load_sim_config(SHIPPED)
    assert sim.start_time.isoformat() == "2023-03-10T00:00:00+00:00"
    (g,) = sim.gliders
    assert g.name == "usf-sam"
    assert (g.start_lat, g.start_lon) == pytest.approx((31.40, -80.87))
    assert g.goto.waypoints == ((31.30, -80.1333),)
    assert g.surfacing.every_s == 4 * 3600
    assert 0.25 < g.dive.horizontal_speed_mps < 0.35
    # the true flow: tide plus a NNE residual, 0.1-0.4 m/s at the start
    s = g.flow.velocity(31.40, -80.87, sim.start_time_s + 3 * 3600.0)
    assert 0.0 < float((s.u ** 2 + s.v ** 2) ** 0.5) < 0.4


def test_other_top_level_keys_are_the_engines_business(tmp_path):
    data = yaml.safe_load(SHIPPED.read_text())
    data.update({"state_dir": "./state", "poll_interval_s": 10, "gliders": [{"name": "x"}]})
    path = tmp_path / "both.yaml"
    path.write_text(yaml.safe_dump(data))
    assert load_sim_config(path).gliders[0].name == "usf-sam"


def _problems(section) -> list[str]:
    with pytest.raises(ConfigError) as err:
        parse_simulation(section)
    return str(err.value).splitlines()


def _section(**glider_over):
    return {"seed": 1, "start_time": "2023-03-10T00:00:00Z", "gliders": [glider_spec(**glider_over)]}


@pytest.mark.parametrize("over, expected", [
    ({"dive": {"vertical_speed_mps": 0}}, "simulation.gliders[0].dive.vertical_speed_mps: must be > 0"),
    ({"dive": {"min_depth_m": 40}}, "simulation.gliders[0].dive.max_depth_m: the deepest inflection"),
    ({"dive": {"pitch_deg": 80, "angle_of_attack_deg": 10}}, "simulation.gliders[0].dive.angle_of_attack_deg:"),
    ({"dive": {"water_depth_m": 7, "min_depth_m": 3}}, "simulation.gliders[0].dive.water_depth_m:"),
    ({"surfacing": {"every_yos": 3}}, "simulation.gliders[0].surfacing: give exactly one of every_min or every_yos"),
    ({"surfacing": {"surface_time_min": 3}}, "simulation.gliders[0].surfacing.surface_time_min: 3 min is too short"),
    ({"gps_noise_m": -1}, "simulation.gliders[0].gps_noise_m: must be >= 0"),
    ({"current_correction": 5}, "simulation.gliders[0].current_correction: expected 0, 1, 2"),
    ({"goto": {"waypoints": [[95, 0]]}}, "simulation.gliders[0].goto.waypoints[0]:"),
    ({"goto": {"num_legs_to_run": 0}}, "simulation.gliders[0].goto: num_legs_to_run 0"),
    ({"goto": {"list_when_wpt_dist_m": 5}}, "simulation.gliders[0].goto.list_when_wpt_dist_m: must be >= 10"),
    ({"flow": {"type": "uniform", "u_mps": "fast", "v_mps": 0}}, "simulation.gliders[0].flow.u_mps"),
    ({"start": [31.4]}, "simulation.gliders[0].start: expected [lat, lon]"),
    ({"name": "a/b"}, "simulation.gliders[0].name:"),
    ({"speed": 3}, "simulation.gliders[0].speed: unknown setting"),
    ({"battery": {"capacity_amphr": 0}}, "simulation.gliders[0].battery.capacity_amphr: must be > 0"),
])
def test_each_mistake_is_one_line_naming_the_setting(over, expected):
    lines = _problems(_section(**over))
    assert any(line.startswith(expected) for line in lines), lines


def test_all_problems_are_listed_together_and_name_the_file(tmp_path):
    section = _section(dive={"vertical_speed_mps": -1}, gps_noise_m=-3)
    section["start_time"] = "2023-03-10T00:00:00"
    del section["gliders"][0]["flow"]
    path = tmp_path / "x.yaml"
    path.write_text(yaml.safe_dump({"simulation": section}))
    with pytest.raises(ConfigError) as err:
        load_sim_config(path)
    lines = str(err.value).splitlines()
    assert all(line.startswith(f"{path}: simulation.") for line in lines)
    for key in ("start_time: needs a time zone", "dive.vertical_speed_mps", "gps_noise_m",
                "gliders[0].flow: missing"):
        assert any(key in line for line in lines), (key, lines)


def test_missing_section_and_duplicate_gliders(tmp_path):
    path = tmp_path / "no-sim.yaml"
    path.write_text("state_dir: ./state\n")
    with pytest.raises(ConfigError, match="simulation: missing"):
        load_sim_config(path)
    section = {"start_time": "2023-03-10T00:00:00Z", "gliders": [glider_spec(), glider_spec()]}
    assert any("configured more than once" in line for line in _problems(section))


def test_shared_flow_serves_gliders_without_their_own():
    shared = {"type": "uniform", "u_mps": 0.1, "v_mps": 0.0}
    spec = glider_spec()
    del spec["flow"]
    sim = parse_simulation({"start_time": "2023-03-10T00:00:00Z", "flow": shared, "gliders": [spec]})
    assert float(sim.gliders[0].flow.velocity(31.4, -80.87, 0.0).u) == 0.1
    assert sim_config().seed == 1
