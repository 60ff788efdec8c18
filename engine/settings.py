"""Reading YAML settings with errors that name the file and the setting.

A `Settings` wraps one mapping from a config file and knows its path in the
file (`gliders[0].mission`). Every problem found is collected, so a pilot sees
all of them at once, one line each, and the engine refuses to start.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Callable

import yaml

from engine.errors import ConfigError

_MISSING = object()


def load_yaml(path: Path | str) -> dict:
    """The top-level mapping of a YAML file, or ConfigError naming the file and line."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read the configuration: {exc.strerror or exc}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"{path}:{mark.line + 1}" if mark is not None else str(path)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ConfigError(f"{where}: not valid YAML: {problem}") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: the configuration must be a mapping of settings, not {type(data).__name__}")
    return data


class Problems:
    """The problems found in one file; `raise_if_any()` turns them into one ConfigError."""

    def __init__(self, source: str):
        self.source = source
        self.lines: list[str] = []

    def add(self, where: str, message: str) -> None:
        self.lines.append(f"{self.source}: {where}: {message}")

    def add_line(self, line: str) -> None:
        """A message that already names its setting (from another module's parser)."""
        self.lines.append(line if line.startswith(self.source) else f"{self.source}: {line}")

    def raise_if_any(self) -> None:
        if self.lines:
            raise ConfigError("\n".join(self.lines))


class Settings:
    """One mapping of a config file, read key by key with type checks."""

    def __init__(self, data: Any, where: str, problems: Problems):
        self.where = where
        self.problems = problems
        if data is None:
            data = {}
        if not isinstance(data, dict):
            problems.add(where, f"expected a mapping of settings, got {_describe(data)}")
            data = {}
        self.data = data
        self._read: set[str] = set()

    def path(self, key: str | int) -> str:
        if isinstance(key, int):
            return f"{self.where}[{key}]"
        return f"{self.where}.{key}" if self.where else key

    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str, default: Any = _MISSING) -> Any:
        self._read.add(key)
        if key not in self.data:
            if default is _MISSING:
                self.problems.add(self.path(key), "missing (required)")
                return None
            return default
        return self.data[key]

    def number(self, key: str, default: Any = _MISSING, *, minimum: float | None = None,
               maximum: float | None = None, positive: bool = False, integer: bool = False) -> Any:
        value = self.raw(key, default)
        if value is None or (value is default and default is not _MISSING):
            return value
        where = self.path(key)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.problems.add(where, f"expected a number, got {_describe(value)}")
            return default if default is not _MISSING else None
        if not math.isfinite(value):
            self.problems.add(where, f"must be a finite number, got {value}")
            return None
        if integer and value != int(value):
            self.problems.add(where, f"expected a whole number, got {value}")
            return None
        if positive and value <= 0:
            self.problems.add(where, f"must be > 0, got {value}")
        if minimum is not None and value < minimum:
            self.problems.add(where, f"must be >= {minimum:g}, got {value}")
        if maximum is not None and value > maximum:
            self.problems.add(where, f"must be <= {maximum:g}, got {value}")
        return int(value) if integer else float(value)

    def text(self, key: str, default: Any = _MISSING, *, choices: tuple[str, ...] | None = None) -> Any:
        value = self.raw(key, default)
        if value is None or (value is default and default is not _MISSING):
            return value
        if not isinstance(value, str) or not value.strip():
            self.problems.add(self.path(key), f"expected text, got {_describe(value)}")
            return None
        if choices is not None and value not in choices:
            self.problems.add(self.path(key), f"must be one of {', '.join(choices)}, got {value!r}")
            return None
        return value

    def flag(self, key: str, default: bool) -> bool:
        value = self.raw(key, default)
        if not isinstance(value, bool):
            self.problems.add(self.path(key), f"expected true or false, got {_describe(value)}")
            return default
        return value

    def position(self, key: str, default: Any = _MISSING) -> tuple[float, float] | None:
        return parse_position(self.raw(key, default), self.path(key), self.problems)

    def section(self, key: str, required: bool = True) -> "Settings":
        value = self.raw(key, _MISSING if required else {})
        return Settings(value, self.path(key), self.problems)

    def items(self, key: str, *, required: bool = True) -> list["Settings"]:
        value = self.raw(key, _MISSING if required else [])
        if value is None:
            return []
        if not isinstance(value, list):
            self.problems.add(self.path(key), f"expected a list, got {_describe(value)}")
            return []
        return [Settings(v, f"{self.path(key)}[{i}]", self.problems) for i, v in enumerate(value)]

    def check(self, ok: bool, key: str, message: str) -> None:
        if not ok:
            self.problems.add(self.path(key), message)

    def guard(self, key: str, build: Callable[[], Any]) -> Any:
        """Run a builder that raises ConfigError/ValueError; record its message under `key`."""
        try:
            return build()
        except (ConfigError, ValueError) as exc:
            for line in str(exc).splitlines():
                if self.path(key) in line:
                    self.problems.add_line(line)
                else:
                    self.problems.add(self.path(key), line)
            return None

    def reject_unknown(self, known: tuple[str, ...] | None = None) -> None:
        """Report keys no one read: a typo must not silently become a default."""
        allowed = set(known) if known is not None else self._read
        for key in self.data:
            if key not in allowed:
                self.problems.add(self.path(str(key)), "unknown setting (a typo?)")


def parse_position(value: Any, where: str, problems: Problems) -> tuple[float, float] | None:
    """A [lat, lon] pair in decimal degrees."""
    if value is None:
        return None
    if (not isinstance(value, (list, tuple)) or len(value) != 2
            or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value)):
        problems.add(where, f"expected [lat, lon] in decimal degrees, got {_describe(value)}")
        return None
    lat, lon = float(value[0]), float(value[1])
    if not (math.isfinite(lat) and math.isfinite(lon)) or abs(lat) > 90 or abs(lon) > 180:
        problems.add(where, f"[{lat}, {lon}] is not a position (lat within ±90, lon within ±180)")
        return None
    return lat, lon


def _describe(value: Any) -> str:
    if isinstance(value, str):
        return repr(value)
    if value is None:
        return "nothing"
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."
