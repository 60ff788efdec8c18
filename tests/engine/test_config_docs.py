"""config/README.md's key table is the schema's: regenerated here, it must match the file."""
import typing

from pydantic import BaseModel

from engine.config import ConfigFile
from engine.config_docs import BEGIN, END, key_table, readme_block, write_readme
from engine.flow.spec import FLOW_MODELS
from tests_paths import CONFIG_DIR


def test_the_readme_key_table_is_the_schemas():
    text = (CONFIG_DIR / "README.md").read_text(encoding="utf-8")
    assert readme_block(text) == key_table(), (
        "config/README.md's key table differs from the schema: run `python -m engine.config_docs --write`")


def test_the_table_covers_engine_keys_simulation_keys_and_flow_types():
    table = key_table()
    for row in ("`gliders[].safety.max_fix_age_h` | number | `6` | 0.1..48 |",
                "`gliders[].glider.waypoint_radius_m` | number | `100` | 10..5000 |",
                "`gliders[].mission.radius_m` | number | `500` | > 0, <= 50000 |",
                "`gliders[].safety.max_leg_km` | number | `30` | > 0, <= 500 |",
                "`simulation.gliders[].dive.pitch_deg` | number | `26` | > 0, <= 80 |",
                "`tide.major_mps` | number | required | 0..3 |",
                "**`type: bounded`**"):
        assert row in table, row


def _models(model, seen):
    if model in seen:
        return
    seen.add(model)
    for info in model.model_fields.values():
        stack = [info.annotation]
        while stack:
            t = stack.pop()
            if isinstance(t, type) and issubclass(t, BaseModel):
                _models(t, seen)
            stack.extend(typing.get_args(t))


def test_every_key_is_documented_where_it_is_defined():
    seen: set = set()
    _models(ConfigFile, seen)
    for model in FLOW_MODELS.values():
        _models(model, seen)
    assert len(seen) > 15
    for model in seen:
        for key, info in model.model_fields.items():
            assert key == "type" and model in FLOW_MODELS.values() or info.description, f"{model.__name__}.{key}"


def test_the_writer_replaces_only_the_block(tmp_path):
    path = tmp_path / "README.md"
    path.write_text(f"# head\n\n{BEGIN}\nstale\n{END}\n\ntail\n", encoding="utf-8")
    assert write_readme(path) is True
    text = path.read_text(encoding="utf-8")
    assert text.startswith("# head\n\n") and text.endswith(f"{END}\n\ntail\n")
    assert readme_block(text) == key_table()
    assert write_readme(path) is False
