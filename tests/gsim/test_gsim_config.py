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


G = "simulation.gliders[0]"


@pytest.mark.parametrize("over, expected", [
    ({"dive": {"vertical_speed_mps": 0}}, f"{G}.dive.vertical_speed_mps: must be > 0, got 0"),
    ({"dive": {"min_depth_m": 40}},
     f"{G}.dive.max_depth_m: the deepest inflection (30 m) must be below min_depth_m (40 m)"),
    ({"dive": {"pitch_deg": 80, "angle_of_attack_deg": 10}},
     f"{G}.dive.angle_of_attack_deg: pitch + attack must stay below 89 deg, got 90"),
    ({"dive": {"water_depth_m": 7, "min_depth_m": 3}},
     f"{G}.dive.water_depth_m: the deepest inflection (2 m) must be below min_depth_m (3 m)"),
    ({"dive": {"max_depth_m": 2000}}, f"{G}.dive.max_depth_m: must be <= 1000, got 2000"),
    ({"surfacing": {"every_yos": 3}}, f"{G}.surfacing: give exactly one of every_min or every_yos"),
    ({"surfacing": {"every_min": None}}, f"{G}.surfacing: give exactly one of every_min or every_yos"),
    ({"surfacing": {"surface_time_min": 3}}, f"{G}.surfacing.surface_time_min: 3 min is too short: the fix, the "
     "call and two dialogs (150 s) must fit before the file pickup and Control-R (180 s and 60 s before diving)"),
    ({"surfacing": {"pickup_before_dive_s": 30}},
     f"{G}.surfacing.pickup_before_dive_s: must be more than resume_before_dive_s (60 s)"),
    ({"gps_noise_m": -1}, f"{G}.gps_noise_m: must be >= 0, got -1"),
    ({"current_correction": 5}, f"{G}.current_correction: expected 0, 1, 2, true or false, got 5"),
    ({"goto": {"waypoints": [[95, 0]]}}, f"{G}.goto.waypoints[0][0]: latitude must be within -90..90, got 95"),
    ({"goto": {"waypoints": [[31, -80]] * 9}}, f"{G}.goto.waypoints: takes at most 8 items, got 9"),
    ({"goto": {"num_legs_to_run": 0}},
     f"{G}.goto.num_legs_to_run: must be -1 (loop), -2 (traverse once) or a number of legs > 0, got 0"),
    ({"goto": {"initial_wpt": 1}}, f"{G}.goto.initial_wpt: must be -2, -1 or an index 0..0 of the waypoints, got 1"),
    ({"goto": {"list_when_wpt_dist_m": 5}}, f"{G}.goto.list_when_wpt_dist_m: must be >= 10, got 5"),
    ({"flow": {"type": "uniform", "u_mps": "fast", "v_mps": 0}}, f"{G}.flow.u_mps: expected a number, got 'fast'"),
    ({"start": [31.4]}, f"{G}.start: expected [lat, lon] in decimal degrees, got [31.4]"),
    ({"name": "a/b"}, f"{G}.name: 'a/b' is not a plain name (1..64 letters, digits, _ . -; not starting with '.'; "
     "no '/' or '..'): it names folders and files"),
    ({"speed": 3}, f"{G}.speed: unknown setting (a typo?)"),
    ({"battery": {"capacity_amphr": 0}}, f"{G}.battery.capacity_amphr: must be > 0, got 0"),
    ({"battery": {"capacity_amphr": "lots"}}, f"{G}.battery.capacity_amphr: expected a number, got 'lots'"),
    ({"imperfections": {"speed_spread_mps": 0.1}}, f"{G}.imperfections.speed_spread_mps: 3 sigma must stay below "
     "the dive's speed (0.276 m/s), got 0.1"),
    ({"imperfections": {"missed_surfacing_probability": 1}},
     f"{G}.imperfections.missed_surfacing_probability: must be < 1, got 1"),
    ({"imperfections": {"compass_bias": 3}}, f"{G}.imperfections.compass_bias: unknown setting (a typo?)"),
])
def test_each_mistake_is_one_line_naming_the_setting(over, expected):
    assert _problems(_section(**over)) == [expected]


def test_all_problems_are_listed_together_and_name_the_file_and_line(tmp_path):
    section = _section(dive={"vertical_speed_mps": -1}, gps_noise_m=-3)
    section["start_time"] = "2023-03-10T00:00:00"
    del section["gliders"][0]["flow"]
    path = tmp_path / "x.yaml"
    path.write_text(yaml.safe_dump({"simulation": section}, sort_keys=False))
    text = path.read_text().splitlines()

    def line(key):
        return next(i for i, t in enumerate(text, 1) if t.strip().startswith(key))

    with pytest.raises(ConfigError) as err:
        load_sim_config(path)
    assert str(err.value).splitlines() == [
        f"{path}:{line('start_time:')}: simulation.start_time: time 2023-03-10T00:00:00 has no time zone (add Z for UTC)",
        f"{path}:{line('- name:')}: {G}.flow: missing (give the true flow here or in simulation.flow)",
        f"{path}:{line('gps_noise_m:')}: {G}.gps_noise_m: must be >= 0, got -3",
        f"{path}:{line('vertical_speed_mps:')}: {G}.dive.vertical_speed_mps: must be > 0, got -1",
    ]


def test_missing_section_and_duplicate_gliders(tmp_path):
    path = tmp_path / "no-sim.yaml"
    path.write_text("state_dir: ./state\n")
    with pytest.raises(ConfigError, match="simulation: missing"):
        load_sim_config(path)
    section = {"start_time": "2023-03-10T00:00:00Z", "gliders": [glider_spec(), glider_spec()]}
    assert _problems(section) == ["simulation.gliders[1].name: glider 'usf-sam' is configured more than once "
                                  "(also gliders[0])"]
    assert _problems({"start_time": "2023-03-10T00:00:00Z", "gliders": []}) == [
        "simulation.gliders: no glider configured"]


def test_shared_flow_serves_gliders_without_their_own():
    shared = {"type": "uniform", "u_mps": 0.1, "v_mps": 0.0}
    spec = glider_spec()
    del spec["flow"]
    sim = parse_simulation({"start_time": "2023-03-10T00:00:00Z", "flow": shared, "gliders": [spec]})
    assert float(sim.gliders[0].flow.velocity(31.4, -80.87, 0.0).u) == 0.1
    assert sim_config().seed == 1
