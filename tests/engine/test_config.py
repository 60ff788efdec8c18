"""A bad configuration refuses to load, naming the file and every bad setting."""
from pathlib import Path

import pytest

from engine.config import load_config
from engine.errors import ConfigError
from tests_paths import CONFIG_DIR

GOOD = """
state_dir: ./state
gliders:
  - name: usf-sam
    dockserver: {path: ./ds}
    mission: {type: line_control, targets: [[31.3, -80.1333], [31.1667, -80.0]], radius_m: 400}
    flow: {type: uniform, u: 0.05, v: 0.1}
    mode: dry_run
    glider: {speed_mps: 0.25, surfacing_interval_h: 3}
    safety: {operating_area: [[30.8, -81.2], [31.8, -81.2], [31.8, -79.6]], max_leg_km: 20}
"""


def write(tmp_path, text) -> Path:
    path = tmp_path / "genios.yaml"
    path.write_text(text)
    return path


def test_a_good_file_and_its_paths_relative_to_the_file(tmp_path, monkeypatch):
    path = write(tmp_path, GOOD)
    monkeypatch.chdir("/")
    config = load_config(path)
    g = config.glider("usf-sam")
    assert config.state_dir == tmp_path / "state"
    assert g.dockserver.path == tmp_path / "ds"
    assert g.mission.kind == "line_control" and g.mission.targets[1] == (31.1667, -80.0)
    assert g.mission.radius_m == 400
    assert g.mode == "dry_run" and g.controller == "genios"
    assert g.glider.speed_mps == 0.25 and g.glider.surfacing_interval_s == 3 * 3600
    assert g.safety.max_leg_km == 20 and len(g.safety.operating_area) == 3
    assert float(g.flow.velocity(31.3, -80.1, 0.0).v) == pytest.approx(0.1)
    assert load_config(path, state_dir=tmp_path / "elsewhere").state_dir == tmp_path / "elsewhere"


def test_the_shipped_configurations_load():
    for name in ("sim-grays-reef-mooring.yaml", "sim-grays-reef-line.yaml", "remote-template.yaml"):
        config = load_config(CONFIG_DIR / name)
        assert config.gliders and config.poll_interval_s == 10


@pytest.mark.parametrize("old, new, message", [
    ("mode: dry_run", "mode: yolo", "gliders[0].mode: must be one of manual, autonomous, dry_run, got 'yolo'"),
    ("radius_m: 400", "radius_m: far", "gliders[0].mission.radius_m: expected a number, got 'far'"),
    ("[[31.3, -80.1333], [31.1667, -80.0]]", "[[31.3, -80.1333]]",
     "gliders[0].mission.targets: line control needs at least two targets, got 1"),
    ("max_leg_km: 20", "max_leg_km: -1", "gliders[0].safety.max_leg_km: must be > 0, got -1"),
    ("speed_mps: 0.25", "speeed_mps: 0.25", "gliders[0].glider.speeed_mps: unknown setting (a typo?)"),
    ("u: 0.05", "u: fast", "gliders[0].flow"),
    ("surfacing_interval_h: 3", "surfacing_interval_h: 30", "longer than the planning horizon"),
])
def test_each_bad_setting_is_named(tmp_path, old, new, message):
    path = write(tmp_path, GOOD.replace(old, new))
    with pytest.raises(ConfigError) as err:
        load_config(path)
    lines = str(err.value).splitlines()
    assert any(line.startswith(f"{path}: ") and message in line for line in lines), lines


def test_every_problem_is_listed_at_once(tmp_path):
    path = write(tmp_path, GOOD.replace("mode: dry_run", "mode: yolo").replace("max_leg_km: 20", "max_leg_km: 0"))
    with pytest.raises(ConfigError) as err:
        load_config(path)
    assert len(str(err.value).splitlines()) == 2


def test_broken_yaml_names_the_line(tmp_path):
    path = write(tmp_path, "gliders:\n  - name: a\n    mission: {type: [\n")
    with pytest.raises(ConfigError, match=rf"^{path}:\d+: not valid YAML"):
        load_config(path)


def test_a_missing_file_is_one_line(tmp_path):
    with pytest.raises(ConfigError, match="cannot read the configuration"):
        load_config(tmp_path / "nope.yaml")


def test_several_gliders_need_a_name(tmp_path):
    two = GOOD + GOOD.split("gliders:\n")[1].replace("usf-sam", "usf-bass")
    config = load_config(write(tmp_path, two))
    with pytest.raises(ConfigError, match="several gliders .*--glider NAME"):
        config.glider(None)
    with pytest.raises(ConfigError, match="no glider named 'x'"):
        config.glider("x")
