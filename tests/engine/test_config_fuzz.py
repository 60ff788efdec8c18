"""Whatever a configuration file holds, loading it gives a configuration or problem lines, never anything else.

Hypothesis writes real files: YAML-ish text and bytes, random documents, and the
shipped configurations (config/*.yaml) damaged line by line and value by value. Each
is loaded as `genios config check` loads it; the only way out besides a
configuration is ConfigError, every line of it naming the file (and a line of it).
The shipped configurations' forecasts are their analytic twins (the demo ADCIRC
file is never written from here).
"""
from __future__ import annotations

import copy
import re
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings, strategies as st

from engine.config import load_config
from engine.errors import ConfigError
from engine.flow.spec import analytic_twin
from tests_paths import CONFIG_DIR

pytestmark = pytest.mark.slow   # about half a minute in all

FUZZ = settings(max_examples=100, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                         HealthCheck.too_slow])
SHIPPED_FUZZ = settings(FUZZ, max_examples=250)


def loads_or_says_why(path: Path) -> None:
    """The property: a configuration, or ConfigError whose every line is `path[:line]: ...`."""
    text = path.read_bytes().decode("utf-8", errors="replace")
    lines_in_file = len(re.findall("\r\n|[\r\n\x85\u2028\u2029]", text)) + 1   # YAML's line breaks
    try:
        load_config(path)
    except ConfigError as exc:
        said = str(exc).splitlines()
        assert said, "an empty ConfigError"
        for line in said:
            m = re.match(rf"{re.escape(str(path))}(?::(\d+))?: \S", line)
            assert m, line
            assert m.group(1) is None or 1 <= int(m.group(1)) <= lines_in_file, (line, lines_in_file)
            assert "Traceback" not in line and "Input should" not in line, line


def shipped() -> dict[str, dict]:
    """Every shipped configuration as data, its forecasts analytic (no file written by loading it)."""
    out = {}
    for path in sorted(CONFIG_DIR.glob("*.yaml")):
        data = yaml.safe_load(path.read_text())
        for g in data.get("gliders", []):
            if "flow" in g:
                g["flow"] = analytic_twin(g["flow"])
        sim = data.get("simulation") or {}
        if "flow" in sim:
            sim["flow"] = analytic_twin(sim["flow"])
        for g in sim.get("gliders", []):
            if "flow" in g:
                g["flow"] = analytic_twin(g["flow"])
        files = list(model_files(data))
        if all(f.is_file() for f in files):     # an example on a real model file needs ../shared/data
            out[path.name] = data
    return out


def model_files(data):
    """The forecast files a configuration reads, made absolute (the fuzzed copies are written elsewhere)."""
    if isinstance(data, dict):
        for key, value in data.items():
            if key == "files" and isinstance(value, list):
                for i, f in enumerate(value):
                    if isinstance(f, str) and not Path(f).is_absolute():
                        value[i] = str((CONFIG_DIR / f).resolve())
                    yield Path(value[i])
            else:
                yield from model_files(value)
    elif isinstance(data, list):
        for item in data:
            yield from model_files(item)


SHIPPED = shipped()

# Values a hand or a tool might leave anywhere: YAML's odd scalars, numbers at the edge of floats
# and ints, times Python cannot make, aliases, tags, collections where scalars go.
NASTY_TOKENS = [
    "", "~", "null", ".nan", ".inf", "-.inf", "1e999", "1.0e+308", "-1.0e+308", "1.0e-300", "0", "-0.0", "1e-9",
    "0x7fffffffffffffffffff", "0b1012", "1:2:3", "9" * 5000, "2023-02-30", "2023-02-30T00:00:00Z",
    "0001-01-01T00:00:00+01:00", "9999-12-31T23:59:59-01:00", "[]", "{}", "[[]]", "{a: 1}", "*nope", "&a x",
    "!!binary AAAA", "!!binary ***", "!!int x", "!!float x", "!!timestamp x", "!!set {a, b}", "!!omap [a: 1]",
    "!!python/object:os.system x", "!custom x", "'quoted'", '"\\u0000"', "yes", "no", "on", "= ", "<<", "? a",
    "| \n  block", "> \n  folded", "%TAG", "@", "`", "\t", "- a", "a: b: c",
]
NASTY = st.one_of(
    st.sampled_from(NASTY_TOKENS),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-10 ** 40, 10 ** 40).map(str),
    st.text(max_size=12),
)
NASTY_VALUES = st.one_of(
    st.none(), st.booleans(), st.floats(allow_nan=True, allow_infinity=True), st.integers(-10 ** 40, 10 ** 40),
    st.text(max_size=12), st.lists(st.floats(-400, 400), max_size=5), st.dictionaries(st.text(max_size=5),
                                                                                        st.integers(), max_size=3),
)


def paths_in(value, path=()):
    yield path
    if isinstance(value, dict):
        for key, item in value.items():
            yield from paths_in(item, path + (key,))
    elif isinstance(value, list):
        for i, item in enumerate(value):
            yield from paths_in(item, path + (i,))


def replaced(data, path, value):
    data = copy.deepcopy(data)
    if not path:
        return value
    target = data
    for part in path[:-1]:
        target = target[part]
    target[path[-1]] = value
    return data


@given(text=st.lists(st.sampled_from(list("abcxyz019.:-[]{},&*!|>#'\"?%@`~<= \t\n") +
                                     ["gliders", "\n  - ", ": ", "\n    ", "&a ", "*a", "<<: ", "!!", "name",
                                      "mission", "type: virtual_mooring", "target: [31.3, -80.1]"]),
                     max_size=80).map("".join))
@FUZZ
def test_yaml_ish_text(tmp_path, text):
    path = tmp_path / "fuzz.yaml"
    path.write_text(text, encoding="utf-8")
    loads_or_says_why(path)


@given(raw=st.binary(max_size=300))
@FUZZ
def test_any_bytes(tmp_path, raw):
    path = tmp_path / "fuzz.yaml"
    path.write_bytes(raw)
    loads_or_says_why(path)


DOCUMENTS = st.recursive(
    st.one_of(st.none(), st.booleans(), st.floats(allow_nan=True, allow_infinity=True),
              st.integers(-10 ** 30, 10 ** 30), st.text(max_size=8), st.sampled_from(["gliders", "mission", "flow"])),
    lambda inner: st.one_of(st.lists(inner, max_size=4),
                            st.dictionaries(st.sampled_from(["gliders", "name", "dockserver", "path", "mission",
                                                             "type", "target", "flow", "safety", "simulation", "x"]),
                                            inner, max_size=4)),
    max_leaves=30)


@given(document=DOCUMENTS)
@FUZZ
def test_random_documents(tmp_path, document):
    path = tmp_path / "fuzz.yaml"
    path.write_text(yaml.safe_dump(document), encoding="utf-8")
    loads_or_says_why(path)


@given(data=st.data())
@SHIPPED_FUZZ
def test_a_shipped_configuration_with_a_value_replaced(tmp_path, data):
    name = data.draw(st.sampled_from(sorted(SHIPPED)), label="name")
    config = SHIPPED[name]
    where = data.draw(st.sampled_from(list(paths_in(config))), label="where")
    value = data.draw(NASTY_VALUES, label="value")
    path = tmp_path / name
    path.write_text(yaml.safe_dump(replaced(config, where, value), sort_keys=False), encoding="utf-8")
    loads_or_says_why(path)


@given(data=st.data())
@SHIPPED_FUZZ
def test_a_shipped_configuration_damaged_line_by_line(tmp_path, data):
    name = data.draw(st.sampled_from(sorted(SHIPPED)), label="name")
    lines = yaml.safe_dump(SHIPPED[name], sort_keys=False).splitlines()
    for _ in range(data.draw(st.integers(1, 3), label="damages")):
        i = data.draw(st.integers(0, len(lines) - 1), label="line")
        how = data.draw(st.sampled_from(["value", "delete", "twice", "insert", "indent", "cut"]), label="how")
        line = lines[i]
        if how == "value":
            head = line.split(": ", 1)[0] if ": " in line else line.rstrip("- ").rstrip()
            lines[i] = f"{head}: {data.draw(NASTY, label='value')}"
        elif how == "delete":
            del lines[i]
        elif how == "twice":
            lines.insert(i, line)
        elif how == "insert":
            indent = line[:len(line) - len(line.lstrip())]
            lines.insert(i, f"{indent}{data.draw(NASTY, label='line')}")
        elif how == "indent":
            lines[i] = data.draw(st.sampled_from(["", " ", "  ", "\t"]), label="indent") + line
        else:
            lines[i] = line[:data.draw(st.integers(0, len(line)), label="cut")]
        if not lines:
            break
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    loads_or_says_why(path)


def test_the_twins_of_the_shipped_configurations_load(tmp_path):
    """The fuzzing starts from configurations that load (else it would only ever test refusals)."""
    for name, config in SHIPPED.items():
        path = tmp_path / name
        path.write_text(yaml.safe_dump(config, sort_keys=False), encoding="utf-8")
        assert load_config(path).gliders, name
