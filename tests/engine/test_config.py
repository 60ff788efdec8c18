"""A bad configuration refuses to load, naming the file, the line and every bad setting."""
import math
import re
from pathlib import Path

import pytest
import yaml
from pydantic import Field

from engine.config import load_config
from engine.errors import ConfigError
from engine.schema import ConfigPath, SchemaModel, check, read_yaml
from tests_paths import CONFIG_DIR

GOOD = """\
state_dir: ./state
gliders:
  - name: usf-sam
    dockserver: {path: ./ds}
    mission: {type: line_control, targets: [[31.3, -80.1333], [31.1667, -80.0]], radius_m: 400}
    flow: {type: uniform, u: 0.05, v: 0.1}
    mode: dry_run
    glider: {speed_mps: 0.25, surfacing_interval_h: 3}
    safety: {operating_area: [[30.8, -81.2], [31.8, -81.2], [31.8, -79.6], [30.8, -79.6]], max_leg_km: 20}
"""

SIM = """\
simulation:
  start_time: 2023-03-10T00:00:00Z
  gliders:
    - name: usf-sam
      start: [31.4, -80.87]
      surfacing: {every_min: 240}
      goto: {waypoints: [[31.3, -80.1333]]}
      flow: {type: uniform, u_mps: 0, v_mps: 0}
      dive: {pitch_deg: 26}
      battery: {voltage_v: 15}
"""


def write(tmp_path, text, name="genios.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def refused(path) -> str:
    """What `load_config` refuses the file with, as the pilot reads it."""
    with pytest.raises(ConfigError) as err:
        load_config(path)
    return str(err.value)


def problems(path) -> list[str]:
    return refused(path).splitlines()


def line_of(text: str, fragment: str) -> int:
    return next(n for n, line in enumerate(text.splitlines(), 1) if fragment in line)


def test_a_good_file_and_its_paths_relative_to_the_file(tmp_path, monkeypatch):
    path = write(tmp_path, GOOD)
    monkeypatch.chdir("/")
    config = load_config(path)
    g = config.glider("usf-sam")
    assert config.path == path and config.journal_path == tmp_path / "state" / "journal.sqlite"
    assert config.state_dir == tmp_path / "state"
    assert g.dockserver.path == tmp_path / "ds"
    assert g.mission.kind == "line_control" and g.mission.targets[1] == (31.1667, -80.0)
    assert g.mission.radius_m == 400
    assert g.mode == "dry_run" and g.mission.planner == "track"
    assert g.glider.speed_mps == 0.25 and g.glider.surfacing_interval_s == 3 * 3600
    assert g.safety.max_leg_km == 20 and len(g.safety.operating_area) == 4
    assert g.safety.max_fix_age_h == 6.0
    assert g.flow_spec == {"type": "uniform", "u": 0.05, "v": 0.1}
    assert float(g.flow.velocity(31.3, -80.1, 0.0).v) == pytest.approx(0.1)
    assert config.simulation is None
    assert load_config(path, state_dir=tmp_path / "elsewhere").state_dir == tmp_path / "elsewhere"


def test_paths_are_taken_from_the_files_folder_wherever_it_is_loaded_from(tmp_path, monkeypatch):
    site = tmp_path / "site"
    site.mkdir()
    path = write(site, GOOD.replace("./state", "../state").replace("./ds", "dockserver/gliders"))
    monkeypatch.chdir(tmp_path)
    config = load_config(Path("site") / "genios.yaml")
    assert config.state_dir == tmp_path / "state"
    assert config.gliders[0].dockserver.path == site / "dockserver" / "gliders"
    absolute = load_config(write(site, GOOD.replace("./ds", "/srv/ds"), "abs.yaml"))
    assert absolute.gliders[0].dockserver.path == Path("/srv/ds")
    default = load_config(write(site, GOOD.replace("state_dir: ./state\n", ""), "default.yaml"))
    assert default.state_dir == site / "state"
    assert path.exists()


class _FileFlow(SchemaModel):
    """A stand-in for a later flow type holding files (adcirc)."""

    files: list[ConfigPath] = Field(description="model output files")


def test_the_path_type_resolves_from_the_file_for_any_model(tmp_path):
    path = write(tmp_path, "files: [fort.64.nc, /data/fort.63.nc]\n")
    doc = read_yaml(path)
    model = check(_FileFlow, doc.data, doc=doc, context={"base_dir": tmp_path})
    assert model.files == [tmp_path / "fort.64.nc", Path("/data/fort.63.nc")]
    with pytest.raises(ConfigError, match=rf"^{path}:1: files\[0\]: expected a path \(text\), got 3$"):
        check(_FileFlow, {"files": [3]}, doc=doc)


@pytest.mark.parametrize("name", sorted(p.name for p in CONFIG_DIR.glob("*.yaml")))
def test_the_shipped_configurations_load(name, request):
    if "shared/data/" in (CONFIG_DIR / name).read_text():
        request.getfixturevalue("shared_data")      # an example on a real model file: skipped (not in CI) without it
    config = load_config(CONFIG_DIR / name)
    assert config.gliders and config.poll_interval_s == 10
    assert config.notes == ()    # in today's spelling: no old key for a pilot to copy
    if name.startswith("sim-"):
        assert [g.name for g in config.simulation.gliders] == [g.name for g in config.gliders]


@pytest.mark.parametrize("old, new, message", [
    ("mode: dry_run", "mode: yolo", "gliders[0].mode: must be one of manual, autonomous, dry_run, got 'yolo'"),
    ("radius_m: 400", "radius_m: far", "gliders[0].mission.radius_m: expected a number, got 'far'"),
    ("radius_m: 400", "radius_m: -5", "gliders[0].mission.radius_m: must be > 0, got -5"),
    ("radius_m: 400", "radius_m: 60000", "gliders[0].mission.radius_m: must be <= 50000, got 60000"),
    ("[[31.3, -80.1333], [31.1667, -80.0]]", "[[31.3, -80.1333]]",
     "gliders[0].mission.targets: needs at least 2 items, got 1"),
    ("[[31.3, -80.1333], [31.1667, -80.0]]", "[[31.3, -80.1333], [31.3, 200]]",
     "gliders[0].mission.targets[1][1]: longitude must be within -180..180, got 200"),
    ("type: line_control", "type: loiter",
     "gliders[0].mission.type: unknown mission type 'loiter' (expected one of: virtual_mooring, line_control)"),
    ("{type: line_control, ", "{", "gliders[0].mission.type: missing (one of: virtual_mooring, line_control)"),
    ("max_leg_km: 20", "max_leg_km: -1", "gliders[0].safety.max_leg_km: must be > 0, got -1"),
    ("max_leg_km: 20", "max_leg_km: 501", "gliders[0].safety.max_leg_km: must be <= 500, got 501"),
    ("max_leg_km: 20", "max_first_waypoint_km: 600",
     "gliders[0].safety.max_first_waypoint_km: must be <= 500, got 600"),
    ("max_leg_km: 20", "max_waypoints: 9", "gliders[0].safety.max_waypoints: must be <= 8, got 9"),
    ("max_leg_km: 20", "max_waypoints: 2.5", "gliders[0].safety.max_waypoints: expected a whole number, got 2.5"),
    ("max_leg_km: 20", "max_fix_age_h: 0", "gliders[0].safety.max_fix_age_h: must be >= 0.1, got 0"),
    ("max_leg_km: 20", "max_fix_age_h: 49", "gliders[0].safety.max_fix_age_h: must be <= 48, got 49"),
    ("[[30.8, -81.2], [31.8, -81.2], [31.8, -79.6], [30.8, -79.6]]", "[[30.8, -81.2], [31.8, -81.2]]",
     "gliders[0].safety.operating_area: expected a polygon: a list of at least three [lat, lon] vertices, "
     "got [[30.8, -81.2], [31.8, -81.2]]"),
    ("[[30.8, -81.2], [31.8, -81.2], [31.8, -79.6], [30.8, -79.6]]", "[[30.8, -81.2], [31.8, -81.2], [31.8, east], [30.8, -79.6]]",
     "gliders[0].safety.operating_area[2][1]: expected a number, got 'east'"),
    ("max_leg_km: 20", "exclusion_areas: [[[31, -80], [31.1, -80], [95, -80.1]]]",
     "gliders[0].safety.exclusion_areas[0][2][0]: latitude must be within -90..90, got 95"),
    ("speed_mps: 0.25", "speeed_mps: 0.25", "gliders[0].glider.speeed_mps: unknown setting (a typo?)"),
    ("speed_mps: 0.25", "speed_mps: 0.25, waypoint_radius_m: 5",
     "gliders[0].glider.waypoint_radius_m: must be >= 10, got 5"),
    ("speed_mps: 0.25", "speed_mps: 0.25, waypoint_radius_m: 6000",
     "gliders[0].glider.waypoint_radius_m: must be <= 5000, got 6000"),
    ("speed_mps: 0.25", "speed_mps: 0.25, current_correction: yes please",
     "gliders[0].glider.current_correction: expected true or false, got 'yes please'"),
    ("u: 0.05", "u: fast", "gliders[0].flow.u: expected a number, got 'fast'"),
    ("surfacing_interval_h: 3", "surfacing_interval_h: 20",
     "gliders[0].glider.surfacing_interval_h: 20 h is longer than the planning horizon horizon_h (12 h)"),
    ("{path: ./ds}", "{path: 3}", "gliders[0].dockserver.path: expected a path (text), got 3"),
    ("{path: ./ds}", "{}", "gliders[0].dockserver.path: missing (required)"),
    ("state_dir: ./state", "state_dir: ./state\npoll_interval_s: 0", "poll_interval_s: must be >= 1, got 0"),
    ("state_dir: ./state", "state_dir: ./state\nhorizon_h: .nan", "horizon_h: expected a finite number, got nan"),
])
def test_each_bad_setting_is_one_line_with_the_file_and_its_line(tmp_path, old, new, message):
    text = GOOD.replace("state_dir: ./state", "state_dir: ./state\nhorizon_h: 12") if "horizon" in message and \
        "nan" not in message else GOOD
    assert old in text
    text = text.replace(old, new)
    path = write(tmp_path, text)
    key = message.split(": ")[0].split(".")[-1].split("[")[0]
    line = line_of(text, new.split("\n")[-1]) if key not in ("mission", "type") else line_of(text, "mission:")
    assert problems(path) == [f"{path}:{line}: {message}"]


def test_every_problem_is_listed_at_once_in_file_order(tmp_path):
    text = GOOD.replace("mode: dry_run", "mode: yolo").replace("max_leg_km: 20", "max_leg_km: 0") \
        .replace("radius_m: 400", "radius_m: -5").replace("  - name: usf-sam", "  - name: usf-sam\n    safty: {}") \
        .replace("state_dir: ./state", "state_dir: ./state\npoll_interval_s: 0")
    path = write(tmp_path, text)
    assert problems(path) == [
        f"{path}:2: poll_interval_s: must be >= 1, got 0",
        f"{path}:5: gliders[0].safty: unknown setting (a typo?)",
        f"{path}:7: gliders[0].mission.radius_m: must be > 0, got -5",
        f"{path}:9: gliders[0].mode: must be one of manual, autonomous, dry_run, got 'yolo'",
        f"{path}:11: gliders[0].safety.max_leg_km: must be > 0, got 0",
    ]


def test_four_flow_mistakes_are_four_lines_at_their_lines(tmp_path):
    flow = """\
    flow:
      type: sum
      fields:
        - {type: uniform, u: fast, v: 0}
        - type: tide
          major_mps: 0.2
          minor_mps: 0.5
        - {type: jet, center: [31.4, -80.9], toward_deg: 30, peak_mps: 1, width_m: -1}
        - type: bounded
          lat_min: 31
          lat_max: 31.5
          lon_min: -81
          lon_max: -80
          field: {type: tidal}
"""
    text = GOOD.replace("    flow: {type: uniform, u: 0.05, v: 0.1}\n", flow)
    path = write(tmp_path, text)
    assert problems(path) == [
        f"{path}:9: gliders[0].flow.fields[0].u: expected a number, got 'fast'",
        f"{path}:12: gliders[0].flow.fields[1].minor_mps: |minor| must not exceed major_mps (0.2), got 0.5",
        f"{path}:13: gliders[0].flow.fields[2].width_m: must be > 0, got -1",
        f"{path}:19: gliders[0].flow.fields[3].field.type: unknown flow type 'tidal' (expected one of: uniform, "
        "tide, jet, rankine_vortex, double_gyre, sum, late, tidal_stream, bounded, adcirc, grid, ocean_model, gliadcirc)",
    ]


def test_engine_and_simulation_problems_come_in_one_report(tmp_path):
    text = GOOD.replace("mode: dry_run", "mode: yolo") + SIM.replace("pitch_deg: 26", "pitch_deg: -3") \
        .replace("voltage_v: 15", "voltag_v: 15")
    path = write(tmp_path, text)
    assert problems(path) == [
        f"{path}:7: gliders[0].mode: must be one of manual, autonomous, dry_run, got 'yolo'",
        f"{path}:18: simulation.gliders[0].dive.pitch_deg: must be > 0, got -3",
        f"{path}:19: simulation.gliders[0].battery.voltag_v: unknown setting (a typo?)",
    ]


def test_a_key_given_twice_is_refused_naming_both_lines(tmp_path):
    text = GOOD.replace("    mode: dry_run\n", "    mode: manual\n    glider: {}\n    mode: autonomous\n")
    path = write(tmp_path, text)
    first, second = line_of(text, "mode: manual"), line_of(text, "mode: autonomous")
    glider_first, glider_second = line_of(text, "glider: {}"), line_of(text, "glider: {speed")
    assert problems(path) == [
        f"{path}:{second}: gliders[0].mode: given twice, on lines {first} and {second} "
        "(YAML would silently keep the last): keep one",
        f"{path}:{glider_second}: gliders[0].glider: given twice, on lines {glider_first} and {glider_second} "
        "(YAML would silently keep the last): keep one",
    ]


def test_a_duplicate_inside_a_flow_mapping_is_refused_too(tmp_path):
    path = write(tmp_path, GOOD.replace("{type: uniform, u: 0.05, v: 0.1}", "{type: uniform, u: 0.05, v: 0.1, u: 1}"))
    assert problems(path) == [f"{path}:6: gliders[0].flow.u: given twice, on lines 6 and 6 "
                              "(YAML would silently keep the last): keep one"]


@pytest.mark.parametrize("old, new, where", [
    ("state_dir: ./state", "state_dir: ./state\nstate_dri: x", "state_dri"),
    ("    mode: dry_run", "    mode: dry_run\n    safty: {}", "gliders[0].safty"),
    ("{path: ./ds}", "{path: ./ds, host: x}", "gliders[0].dockserver.host"),
    ("radius_m: 400}", "radius_m: 400, radius: 3}", "gliders[0].mission.radius"),
    ("v: 0.1}", "v: 0.1, w: 0}", "gliders[0].flow.w"),
    ("surfacing_interval_h: 3}", "surfacing_interval_h: 3, battery: 1}", "gliders[0].glider.battery"),
    ("max_leg_km: 20}", "max_leg_km: 20, max_legs: 2}", "gliders[0].safety.max_legs"),
    ("start_time: 2023", "strat_time: 1\n  start_time: 2023", "simulation.strat_time"),
    ("start: [31.4", "begin: 1\n      start: [31.4", "simulation.gliders[0].begin"),
    ("pitch_deg: 26}", "pitch_deg: 26, roll_deg: 3}", "simulation.gliders[0].dive.roll_deg"),
    ("{every_min: 240}", "{every_min: 240, every_hour: 4}", "simulation.gliders[0].surfacing.every_hour"),
    ("[[31.3, -80.1333]]}", "[[31.3, -80.1333]], loop: true}", "simulation.gliders[0].goto.loop"),
    ("voltage_v: 15}", "voltage_v: 15, amps: 1}", "simulation.gliders[0].battery.amps"),
    ("u_mps: 0, v_mps: 0}", "u_mps: 0, v_mps: 0, z: 0}", "simulation.gliders[0].flow.z"),
])
def test_unknown_keys_are_refused_at_every_level(tmp_path, old, new, where):
    text = GOOD + SIM
    assert old in text
    text = text.replace(old, new)
    path = write(tmp_path, text)
    key = where.split(".")[-1]
    assert problems(path) == [f"{path}:{line_of(text, key + ':')}: {where}: unknown setting (a typo?)"]


@pytest.mark.parametrize("name", ["../evil", "a/b", ".hidden", "a..b", "x" * 65, "sp ace", ""])
def test_glider_names_must_be_plain_file_names(tmp_path, name):
    text = GOOD.replace("name: usf-sam", f"name: {name!r}")
    path = write(tmp_path, text)
    (line,) = problems(path)
    assert line.startswith(f"{path}:3: gliders[0].name: "), line
    assert "not a plain name" in line or "expected the glider's name" in line


def test_simulated_glider_names_must_be_plain_too(tmp_path):
    text = GOOD + SIM.replace("    - name: usf-sam", "    - name: ../usf-sam")
    path = write(tmp_path, text)
    (line,) = [p for p in problems(path) if "simulation" in p]
    assert line.startswith(f"{path}:13: simulation.gliders[0].name: '../usf-sam' is not a plain name"), line


def test_a_number_is_not_a_glider_name(tmp_path):
    path = write(tmp_path, GOOD.replace("name: usf-sam", "name: 1033"))
    assert problems(path) == [f"{path}:3: gliders[0].name: expected the glider's name (text), got 1033"]


def test_plain_names_load(tmp_path):
    for name in ("unit_1033", "usf-sam", "Sam.2", "_x"):
        assert load_config(write(tmp_path, GOOD.replace("usf-sam", name))).gliders[0].name == name


def test_a_glider_configured_twice_is_refused(tmp_path):
    text = GOOD + GOOD.split("gliders:\n")[1]
    path = write(tmp_path, text)
    assert problems(path) == [f"{path}:10: gliders[1].name: glider 'usf-sam' is configured more than once "
                              "(also gliders[0])"]


@pytest.mark.parametrize("targets, message", [
    ("[[31.3, -80.1333], [31.3, -80.1333]]", "gliders[0].mission.targets[1]: coincides with targets[0] (0 m apart, "
     "within radius_m 400 m): consecutive targets must be farther apart than radius_m"),
    ("[[31.3, -80.1333], [31.3015, -80.1333]]", "gliders[0].mission.targets[1]: coincides with targets[0] (167 m "
     "apart, within radius_m 400 m): consecutive targets must be farther apart than radius_m"),
    ("[[31.3, -80.1333], [31.1667, -80.0], [31.3, -80.1333]]", "gliders[0].mission.targets[0]: coincides with "
     "targets[2] (0 m apart, within radius_m 400 m): consecutive targets must be farther apart than radius_m"),
])
def test_line_control_targets_that_coincide_are_refused(tmp_path, targets, message):
    path = write(tmp_path, GOOD.replace("[[31.3, -80.1333], [31.1667, -80.0]]", targets))
    assert problems(path) == [f"{path}:5: {message}"]


def test_a_shuttle_over_three_targets_and_back_loads(tmp_path):
    targets = "[[31.3, -80.1333], [31.1667, -80.0], [31.0, -79.9], [31.1667, -80.0]]"
    config = load_config(write(tmp_path, GOOD.replace("[[31.3, -80.1333], [31.1667, -80.0]]", targets)))
    assert len(config.gliders[0].mission.targets) == 4


def test_safety_rules_are_read_with_their_defaults(tmp_path):
    text = GOOD.replace("max_leg_km: 20}", "max_leg_km: 20, max_fix_age_h: 2.5, max_waypoints: 4,\n"
                        "             exclusion_areas: [[[31, -80], [31.1, -80], [31.1, -80.1]]]}")
    safety = load_config(write(tmp_path, text)).gliders[0].safety
    assert (safety.max_fix_age_h, safety.max_waypoints, safety.max_first_waypoint_km) == (2.5, 4, 30.0)
    assert safety.exclusion_areas == (((31.0, -80.0), (31.1, -80.0), (31.1, -80.1)),)


def test_the_default_forecast_is_no_current(tmp_path):
    g = load_config(write(tmp_path, GOOD.replace("    flow: {type: uniform, u: 0.05, v: 0.1}\n", ""))).gliders[0]
    assert g.flow_spec == {"type": "uniform", "u_mps": 0.0, "v_mps": 0.0}
    assert float(g.flow.velocity(31.3, -80.1, 0.0).u) == 0.0


def test_broken_yaml_names_the_line(tmp_path):
    path = write(tmp_path, "gliders:\n  - name: a\n    mission: {type: [\n")
    with pytest.raises(ConfigError, match=rf"^{path}:4: not valid YAML: [^\n]+$"):
        load_config(path)


def test_a_file_that_is_not_utf8_is_one_line(tmp_path):
    path = tmp_path / "latin1.yaml"
    path.write_bytes(GOOD.replace("usf-sam", "usf-sam\n    # café").encode("latin-1"))
    assert refused(path) == f"{path}:4: not UTF-8 text (byte 0xe9): save the file as UTF-8"


@pytest.mark.parametrize("text, message", [
    ("- a\n- b\n", ":1: the configuration must be a mapping of settings (key: value lines), not a list"),
    ("just words\n", ":1: the configuration must be a mapping of settings (key: value lines), not the value "
     "'just words'"),
    ("", ": gliders: missing (required)"),
    ("gliders: []\n", ":1: gliders: no glider configured"),
    ("a: 1\n\tb: 2\n", ":2: not valid YAML: found character '\\t' that cannot start any token"),
    ("a: \x01\n", ":1: not valid YAML: character #x0001 is not allowed in YAML text"),
])
def test_a_file_that_is_no_configuration_is_one_line(tmp_path, text, message):
    path = write(tmp_path, text)
    assert refused(path) == f"{path}{message}"


def test_a_missing_file_is_one_line(tmp_path):
    with pytest.raises(ConfigError, match="cannot read the configuration"):
        load_config(tmp_path / "nope.yaml")


def test_anchors_and_aliases_share_a_flow_and_report_at_the_anchor(tmp_path):
    text = GOOD.replace("flow: {type: uniform, u: 0.05, v: 0.1}", "flow: &f {type: uniform, u: 0.05, v: 0.1}") + \
        SIM.replace("flow: {type: uniform, u_mps: 0, v_mps: 0}", "flow: *f")
    config = load_config(write(tmp_path, text))
    assert config.simulation.gliders[0].flow == config.gliders[0].flow
    path = write(tmp_path, text.replace("u: 0.05", "u: fast"), "bad.yaml")
    assert problems(path) == [f"{path}:6: gliders[0].flow.u: expected a number, got 'fast'",
                              f"{path}:6: simulation.gliders[0].flow.u: expected a number, got 'fast'"]


def test_several_gliders_need_a_name(tmp_path):
    two = GOOD + GOOD.split("gliders:\n")[1].replace("usf-sam", "usf-bass")
    config = load_config(write(tmp_path, two))
    with pytest.raises(ConfigError, match="several gliders .*--glider NAME"):
        config.glider(None)
    with pytest.raises(ConfigError, match="no glider named 'x'"):
        config.glider("x")


def test_configurations_written_by_code_load(tmp_path):
    data = yaml.safe_load(GOOD)
    data["gliders"][0]["glider"]["current_correction"] = True
    config = load_config(write(tmp_path, yaml.safe_dump(data)))
    assert config.gliders[0].glider.current_correction is True


def _leaf_paths(value, path=()):
    if isinstance(value, dict):
        for key, item in value.items():
            yield from _leaf_paths(item, path + (key,))
    elif isinstance(value, list) and value and isinstance(value[0], (dict, list)):
        for i, item in enumerate(value):
            yield from _leaf_paths(item, path + (i,))
    yield path


def _replaced(data, path, value):
    import copy

    data = copy.deepcopy(data)
    target = data
    for part in path[:-1]:
        target = target[part]
    target[path[-1]] = value
    return data


def test_any_wrong_value_anywhere_reads_as_a_sentence_with_its_line(tmp_path):
    """Every key, given every kind of wrong value: a pilot's line each, never pydantic's wording."""
    data = yaml.safe_load(GOOD + SIM)
    paths = [p for p in _leaf_paths(data) if p]
    assert len(paths) > 30
    for n, path in enumerate(paths):
        for value in (None, "x", 3, True, [], {}, -1.5, [1, "a"]):
            file = write(tmp_path, yaml.safe_dump(_replaced(data, path, value), sort_keys=False), f"{n}.yaml")
            try:
                load_config(file)
            except ConfigError as exc:
                for line in str(exc).splitlines():
                    assert re.match(rf"{re.escape(str(file))}:\d+: \S+: \S", line), (path, value, line)
                    assert "Input should" not in line and "Field required" not in line, (path, value, line)


# ---------------------------------------------------------------------------- the loader's bounds

BOMB = """\
a: &a ["x","x","x","x","x","x","x","x","x"]
b: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a]
c: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b]
d: &d [*c,*c,*c,*c,*c,*c,*c,*c,*c]
e: &e [*d,*d,*d,*d,*d,*d,*d,*d,*d]
f: &f [*e,*e,*e,*e,*e,*e,*e,*e,*e]
g: &g [*f,*f,*f,*f,*f,*f,*f,*f,*f]
"""


@pytest.mark.parametrize("text, message", [
    (BOMB, ":5: the alias *d repeats 7381 values, taking the file past 50000 keys and values (an alias counting "
           "all it repeats): a configuration never is this large"),
    ("gliders: " + "[" * 10_000 + "]" * 10_000 + "\n",
     ":1: lists and mappings nested more than 32 deep: a configuration never is (the rest is not read)"),
    ("".join(" " * i + "a:\n" for i in range(40)) + " " * 40 + "1\n",
     ":33: lists and mappings nested more than 32 deep: a configuration never is (the rest is not read)"),
    ("gliders: &g\n  - name: a\n    loop: *g\n",
     ":3: the alias *g is inside the list it names (&g, line 1): a configuration cannot contain itself"),
    (GOOD.replace("    mode: dry_run\n", "    <<: {mode: autonomous}\n"),
     ":7: '<<' (a YAML merge key) is refused: it hides which line sets a setting; write the settings out (an "
     "anchor and alias may share a whole section)"),
    (GOOD + SIM.replace("2023-03-10T00:00:00Z", "2023-02-30T00:00:00Z"),
     ":11: not valid YAML: cannot read '2023-02-30T00:00:00Z' as !!timestamp: day is out of range for month"),
    ("poll_interval_s: " + "9" * 5000 + "\n", ":1: not valid YAML: cannot read '999999999999999999999999999999999999..."
     " as !!int: Exceeds the limit (4300 digits) for integer string conversion: value has 5000 digits; use "
     "sys.set_int_max_str_digits() to increase the limit"),
    ("a: !!timestamp x\n", ":1: not valid YAML: cannot read 'x' as !!timestamp"),
])
def test_a_file_no_configuration_could_be_is_refused_in_one_line_before_it_is_built(tmp_path, text, message):
    path = write(tmp_path, text)
    assert refused(path) == f"{path}{message}"


def test_a_file_larger_than_a_configuration_is_refused_unread(tmp_path):
    path = write(tmp_path, GOOD + "#" * 1_000_000 + "\n")
    assert refused(path) == f"{path}: larger than 1 MB: a configuration never is (refused unread)"


def test_aliases_within_the_budget_and_a_long_polygon_still_load(tmp_path):
    ring = [[31.6 + 0.1 * math.sin(2 * math.pi * k / 1500), -80.8 + 0.1 * math.cos(2 * math.pi * k / 1500)]
            for k in range(1500)]
    text = GOOD.replace("max_leg_km: 20}", f"max_leg_km: 20, exclusion_areas: [&zone {ring}]}}")
    text += GOOD.split("gliders:\n")[1].replace("usf-sam", "usf-bass").replace("max_leg_km: 20}", "max_leg_km: 20, "
                                                                               "exclusion_areas: [*zone]}")
    config = load_config(write(tmp_path, text.replace("[31.3, -80.1333], [31.1667", "[31.0, -80.4], [31.1667")))
    assert [len(g.safety.exclusion_areas[0]) for g in config.gliders] == [1500, 1500]


# ---------------------------------------------------------------------------- what is physically possible

AREA = "[[30.8, -81.2], [31.8, -81.2], [31.8, -79.6], [30.8, -79.6]]"


@pytest.mark.parametrize("old, new, message", [
    (AREA, "[[30.8, -81.2], [31.8, -81.2], [30.8, -79.6], [31.8, -79.6]]",
     "gliders[0].safety.operating_area: its edges [1]-[2] and [3]-[0] cross or touch: list the vertices in order "
     "around the area, each once (a bow-tie or a figure eight is two areas, not one)"),
    (AREA, "[[30.8, -81.2], [31.8, -81.2], [31.3, -80.4], [31.8, -79.6], [30.8, -79.6], [31.3, -80.4]]",
     "gliders[0].safety.operating_area: its edges [1]-[2] and [4]-[5] cross or touch: list the vertices in order "
     "around the area, each once (a bow-tie or a figure eight is two areas, not one)"),
    (AREA, "[[30.8, -81.2], [31.8, -81.2], [31.8, -81.2], [30.8, -81.2]]",
     "gliders[0].safety.operating_area: expected a polygon of at least three distinct vertices, got 2"),
    (AREA, "[[30.8, -81.2], [31.3, -81.2], [31.8, -81.2]]",
     "gliders[0].safety.operating_area: its edges [0]-[1] and [2]-[0] cross or touch: list the vertices in order "
     "around the area, each once (a bow-tie or a figure eight is two areas, not one)"),
    ("[[31.3, -80.1333], [31.1667, -80.0]]", "[[31.8, -80.1333], [31.1667, -80.0]]",
     "gliders[0].mission.targets[0]: [31.8, -80.1333] is 0 m from the edge of safety.operating_area: the planner "
     "keeps its waypoints 300 m clear of the edge, so it could never steer the glider there"),
    ("[[31.3, -80.1333], [31.1667, -80.0]]", "[[31.3, -80.1333], [31.1667, -79.6025]]",
     "gliders[0].mission.targets[1]: [31.1667, -79.6025] is 238 m from the edge of safety.operating_area: the "
     "planner keeps its waypoints 300 m clear of the edge, so it could never steer the glider there"),
    ("max_leg_km: 20}", "max_leg_km: 20, exclusion_areas: [[[31.302, -80.2], [31.302, -80.0], [31.4, -80.1]]]}",
     "gliders[0].mission.targets[0]: [31.3, -80.1333] is 222 m from safety.exclusion_areas[0]: the planner keeps "
     "its waypoints 300 m clear of the edge, so it could never steer the glider there"),
    ("speed_mps: 0.25", "speed_mps: 1.0e-9", "gliders[0].glider.speed_mps: must be >= 0.1, got 1e-09"),
    ("speed_mps: 0.25", "speed_mps: 2.5", "gliders[0].glider.speed_mps: must be <= 2, got 2.5"),
    ("{type: uniform, u: 0.05, v: 0.1}", "{type: tide, major_mps: 0.2, period_s: 1.0e-300}",
     "gliders[0].flow.period_s: must be >= 3600, got 1e-300"),
    ("{type: uniform, u: 0.05, v: 0.1}", "{type: uniform, u_mps: 1.0e+308, v_mps: 0}",
     "gliders[0].flow.u_mps: must be <= 3, got 1e+308"),
    ("{type: uniform, u: 0.05, v: 0.1}", "{type: uniform, u: 0.05, v: -3.5}", "gliders[0].flow.v: must be >= -3, got -3.5"),
    ("{type: uniform, u: 0.05, v: 0.1}", "{type: uniform, speed_mps: 4, toward_deg: 30}",
     "gliders[0].flow.speed_mps: must be <= 3, got 4"),
    ("{type: uniform, u: 0.05, v: 0.1}", "{type: jet, center: [31.3, -80.1], toward_deg: 30, peak_mps: -9, "
     "width_m: 1000}", "gliders[0].flow.peak_mps: must be >= -3, got -9"),
    ("{type: uniform, u: 0.05, v: 0.1}", "{type: rankine_vortex, center: [31.3, -80.1], core_radius_m: 1000, "
     "max_speed_mps: 5}", "gliders[0].flow.max_speed_mps: must be <= 3, got 5"),
    ("{type: uniform, u: 0.05, v: 0.1}", "{type: double_gyre, lat_min: 30, lat_max: 32, lon_min: -82, lon_max: -79, "
     "speed_mps: 0.2, period_s: 60}", "gliders[0].flow.period_s: must be >= 3600, got 60"),
])
def test_what_no_glider_could_meet_is_refused_in_one_line(tmp_path, old, new, message):
    assert old in GOOD
    text = GOOD.replace(old, new)
    path = write(tmp_path, text)
    line = line_of(text, "mission:" if message.startswith("gliders[0].mission") else new)
    assert problems(path) == [f"{path}:{line}: {message}"]


def test_a_polygon_closed_by_repeating_its_first_vertex_and_a_target_well_inside_load(tmp_path):
    text = GOOD.replace(AREA, "[[30.8, -81.2], [31.8, -81.2], [31.8, -79.6], [30.8, -79.6], [30.8, -81.2]]") \
        .replace("[31.1667, -80.0]]", "[31.1667, -79.6035]]")
    g = load_config(write(tmp_path, text)).gliders[0]
    assert len(g.safety.operating_area) == 5 and g.mission.targets[1] == (31.1667, -79.6035)


def test_a_key_that_is_not_a_word_is_quoted_so_it_can_be_seen(tmp_path):
    text = GOOD.replace("    mode: dry_run\n", "    mode: dry_run\n    ' ': 1\n    a.b: 2\n")
    path = write(tmp_path, text)
    assert problems(path) == [f"{path}:8: gliders[0].' ': unknown setting (a typo?)",
                              f"{path}:9: gliders[0].'a.b': unknown setting (a typo?)"]
