"""`genios config check` says ok or lists every problem; `genios config keys` prints the table."""
import pytest
import yaml

from engine.cli import main
from engine.config_docs import key_table
from tests_paths import CONFIG_DIR


@pytest.mark.parametrize("name", sorted(p.name for p in CONFIG_DIR.glob("*.yaml")))
def test_the_shipped_files_check_ok(capsys, name, request):
    path = CONFIG_DIR / name
    if "shared/data/" in path.read_text():
        request.getfixturevalue("shared_data")      # an example on a real model file: skipped (not in CI) without it
    assert main(["config", "check", "--config", str(path)]) == 0
    name = yaml.safe_load(path.read_text())["gliders"][0]["name"]   # usf-sam, or a benchmark's glider
    assert capsys.readouterr().out == f"{path}: ok (1 glider: {name})\n"


def test_two_gliders_are_named(tmp_path, capsys):
    glider = "  - name: {}\n    dockserver: {{path: ./ds}}\n    mission: {{type: virtual_mooring, target: [31.3, -80.1]}}\n"
    path = tmp_path / "two.yaml"
    path.write_text("gliders:\n" + glider.format("usf-sam") + glider.format("usf-bass"))
    assert main(["config", "check", "--config", str(path)]) == 0
    assert capsys.readouterr().out == f"{path}: ok (2 gliders: usf-sam, usf-bass)\n"


def test_problems_are_listed_one_per_line_with_exit_status_2(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text("poll_interval_s: 0\n"
                    "gliders:\n"
                    "  - name: usf-sam\n"
                    "    dockserver: {path: ./ds}\n"
                    "    mission: {type: virtual_mooring, target: [31.3, -80.1], radius_m: -5}\n"
                    "    mode: manual\n"
                    "    mode: autonomous\n")
    assert main(["config", "check", "--config", str(path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.splitlines() == [
        f"genios config: {path}:1: poll_interval_s: must be >= 1, got 0",
        f"genios config: {path}:5: gliders[0].mission.radius_m: must be > 0, got -5",
        f"genios config: {path}:7: gliders[0].mode: given twice, on lines 6 and 7 "
        "(YAML would silently keep the last): keep one",
    ]


def test_a_missing_file_is_one_line(tmp_path, capsys):
    assert main(["config", "check", "--config", str(tmp_path / "nope.yaml")]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith(f"genios config: {tmp_path / 'nope.yaml'}: cannot read the configuration")


def test_keys_prints_the_generated_table(capsys):
    assert main(["config", "keys"]) == 0
    assert capsys.readouterr().out == key_table() + "\n"
