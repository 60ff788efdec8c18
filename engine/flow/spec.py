"""Build an analytic flow field from a configuration mapping (the `flow:` section of a YAML file).

`flow_from_spec(spec, where="flow")` returns a FlowField; anything wrong raises
`engine.errors.ConfigError` with one line naming the setting, e.g.
`flow.fields[1].major_mps: expected a number, got 'abc'`.

Every mapping has a `type` and only the keys listed for it. Positions are
`[lat, lon]` in signed decimal degrees. Bearings are degrees clockwise from
true north, and name the direction the water flows TOWARD. Times (`epoch`) are
POSIX seconds or an ISO-8601 timestamp with a time zone (`2023-03-01T00:00:00Z`).

type: uniform           the same current everywhere
    u_mps, v_mps        east and north components (m/s); `u` and `v` are accepted short forms
                        (`{type: uniform, u: 0.1, v: 0}`). Or instead:
    speed_mps, toward_deg   speed (m/s, >= 0) and the bearing it flows toward

type: tide              a tidal ellipse (see engine.flow.tide for the formula)
    major_mps           semi-major axis: peak current (m/s, >= 0), required
    minor_mps           semi-minor axis (m/s, |minor| <= major); > 0 turns counter-
                        clockwise, < 0 clockwise, 0 rectilinear. Default 0
    major_axis_deg      bearing of the major axis: where the current flows at phase 0. Default 0
    phase_deg           phase lag (degrees) at `reference`. Default 0
    period_s            Default 44712 (M2, 12.42 h)
    epoch               when the phase angle is zero (before the lag). Default 0 (1970-01-01)
    reference           [lat, lon] the gradients are measured from; required with gradients
    amplitude_gradient_per_km   [east, north]: fractional change of both axes per km
                        east / north of `reference` (scale never below 0). Default [0, 0]
    phase_gradient_deg_per_km   [east, north]: phase lag change (degrees) per km. Default [0, 0]

type: jet               a straight jet
    center              [lat, lon] of a point on the axis, required
    toward_deg          bearing the jet flows toward, required
    peak_mps            speed on the axis (m/s), required
    width_m             > 0; speed is peak·sech²(d/width) or peak·exp(-(d/width)²) at d metres
                        from the axis, required
    profile             sech2 (default) or gaussian

type: rankine_vortex    solid-body core, 1/r outside
    center              [lat, lon], required
    core_radius_m       > 0, required; the speed peaks here
    max_speed_mps       >= 0, required
    rotation            counterclockwise (default) or clockwise

type: double_gyre       the classic time-periodic double gyre in a lat/lon box; OUTSIDE beyond it
    lat_min, lat_max, lon_min, lon_max   the box, required
    speed_mps           peak east-west speed (m/s), required
    epsilon             wobble of the dividing line, 0..0.5 (default 0.25)
    period_s            period of the wobble. Default 44712 (M2)
    epoch               Default 0

type: sum               adds the velocities of `fields`; a point's status is the worst of its parts
    fields              a non-empty list of flow mappings

type: bounded           `field` inside a lat/lon box, OUTSIDE beyond it
    field               a flow mapping
    lat_min, lat_max, lon_min, lon_max

Example: the Gray's Reef shelf (31.4 N, 80.9 W; the shelf runs NNE-SSW, along-
shelf bearing ~30/210 degrees; offshore is ESE, bearing ~120). Illustrative
numbers, not a fitted model. An M2 ellipse across the shelf, turning clockwise:
0.2 m/s at the reef, 0.3 m/s 50 km inshore and 0.1 m/s 50 km offshore (scale
+0.01 per km toward bearing 300 = [-0.00866, 0.005]), its phase lag growing
0.2 degree per km offshore ([0.173, -0.1]); plus an along-shelf residual toward
30 degrees: 0.05 m/s everywhere and a 0.10 m/s jet on an axis 30 km offshore,
so 0.15 m/s offshore, about 0.11 m/s at the reef, 0.05 m/s far inshore:

    flow:
      type: sum
      fields:
        - type: tide
          major_mps: 0.2
          minor_mps: -0.05
          major_axis_deg: 300
          epoch: 2023-03-01T00:00:00Z
          reference: [31.4, -80.9]
          amplitude_gradient_per_km: [-0.00866, 0.005]
          phase_gradient_deg_per_km: [0.173, -0.1]
        - type: uniform
          speed_mps: 0.05
          toward_deg: 30
        - type: jet
          center: [31.265, -80.627]
          toward_deg: 30
          peak_mps: 0.10
          width_m: 40000
"""
from __future__ import annotations

import math
from datetime import datetime
from typing import Any, Callable, Mapping

from engine.errors import ConfigError
from engine.flow.analytic import Bounded, DoubleGyre, Jet, RankineVortex, Sum, Uniform
from engine.flow.base import FlowField
from engine.flow.tide import M2_PERIOD_S, Tide

_MISSING = object()


class _Settings:
    """One mapping being read: tracks its path and the keys it allows."""

    def __init__(self, spec: Any, where: str, allowed: tuple[str, ...]):
        if not isinstance(spec, Mapping):
            raise ConfigError(f"{where}: expected a mapping with a 'type', got {_show(spec)}")
        self.spec, self.where = spec, where
        for key in spec:
            if key != "type" and key not in allowed:
                raise ConfigError(
                    f"{self.path(key)}: unknown key for a {spec.get('type')} flow "
                    f"(expected one of: {', '.join(allowed)})"
                )

    def path(self, key: str) -> str:
        return f"{self.where}.{key}"

    def has(self, key: str) -> bool:
        return key in self.spec

    def raw(self, key: str, default: Any = _MISSING) -> Any:
        if key in self.spec:
            return self.spec[key]
        if default is _MISSING:
            raise ConfigError(f"{self.path(key)}: missing (a {self.spec.get('type')} flow needs it)")
        return default

    def number(self, key: str, default: Any = _MISSING, *, low: float | None = None,
               high: float | None = None, positive: bool = False) -> float:
        value = _as_number(self.raw(key, default), self.path(key))
        if positive and not value > 0:
            raise ConfigError(f"{self.path(key)}: must be positive, got {value:g}")
        if low is not None and value < low:
            raise ConfigError(f"{self.path(key)}: must be at least {low:g}, got {value:g}")
        if high is not None and value > high:
            raise ConfigError(f"{self.path(key)}: must be at most {high:g}, got {value:g}")
        return value

    def pair(self, key: str, default: Any = _MISSING) -> tuple[float, float]:
        value = self.raw(key, default)
        if isinstance(value, (str, bytes, Mapping)) or not hasattr(value, "__len__") or len(value) != 2:
            raise ConfigError(f"{self.path(key)}: expected a list of two numbers, got {_show(value)}")
        return tuple(_as_number(x, f"{self.path(key)}[{i}]") for i, x in enumerate(value))

    def position(self, key: str) -> tuple[float, float]:
        lat, lon = self.pair(key)
        if not -90.0 <= lat <= 90.0:
            raise ConfigError(f"{self.path(key)}[0]: latitude must be within -90..90, got {lat:g}")
        if not -180.0 <= lon <= 180.0:
            raise ConfigError(f"{self.path(key)}[1]: longitude must be within -180..180, got {lon:g}")
        return lat, lon

    def choice(self, key: str, options: tuple[str, ...], default: str) -> str:
        value = self.raw(key, default)
        if value not in options:
            raise ConfigError(f"{self.path(key)}: expected one of {', '.join(options)}, got {_show(value)}")
        return value

    def epoch(self, key: str) -> float:
        value = self.raw(key, 0.0)
        if isinstance(value, str):
            try:
                value = datetime.fromisoformat(value.replace("Z", "+00:00"))
            except ValueError:
                raise ConfigError(
                    f"{self.path(key)}: expected POSIX seconds or an ISO-8601 time like "
                    f"2023-03-01T00:00:00Z, got {_show(value)}"
                ) from None
        if isinstance(value, datetime):
            if value.tzinfo is None:
                raise ConfigError(f"{self.path(key)}: time {value.isoformat()} has no time zone (add Z for UTC)")
            return value.timestamp()
        return _as_number(value, self.path(key))

    def box(self) -> tuple[float, float, float, float]:
        lat_min = self.number("lat_min", low=-90.0, high=90.0)
        lat_max = self.number("lat_max", low=-90.0, high=90.0)
        lon_min = self.number("lon_min", low=-180.0, high=180.0)
        lon_max = self.number("lon_max", low=-180.0, high=180.0)
        if not lat_min < lat_max:
            raise ConfigError(f"{self.path('lat_max')}: must be greater than lat_min ({lat_min:g}), got {lat_max:g}")
        if not lon_min < lon_max:
            raise ConfigError(f"{self.path('lon_max')}: must be greater than lon_min ({lon_min:g}), got {lon_max:g}")
        return lat_min, lat_max, lon_min, lon_max


def _show(value: Any) -> str:
    text = repr(value) if isinstance(value, str) else type(value).__name__ if isinstance(value, (Mapping, list, tuple)) else repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _as_number(value: Any, path: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{path}: expected a number, got {_show(value)}")
    if not math.isfinite(value):
        raise ConfigError(f"{path}: expected a finite number, got {value!r}")
    return float(value)


def _uniform(s: _Settings) -> FlowField:
    for long, short in (("u_mps", "u"), ("v_mps", "v")):
        if s.has(long) and s.has(short):
            raise ConfigError(f"{s.path(short)}: the same setting as {long}; give one of them")
    u_key = "u" if s.has("u") else "u_mps"
    v_key = "v" if s.has("v") else "v_mps"
    if s.has("speed_mps") or s.has("toward_deg"):
        if s.has(u_key) or s.has(v_key):
            raise ConfigError(f"{s.where}: give either u_mps and v_mps or speed_mps and toward_deg, not both")
        return Uniform.toward(s.number("speed_mps", low=0.0), s.number("toward_deg"))
    return Uniform(s.number(u_key), s.number(v_key))


def _tide(s: _Settings) -> FlowField:
    major = s.number("major_mps", low=0.0)
    minor = s.number("minor_mps", 0.0)
    if abs(minor) > major:
        raise ConfigError(f"{s.path('minor_mps')}: |minor| must not exceed major_mps ({major:g}), got {minor:g}")
    amplitude_gradient = s.pair("amplitude_gradient_per_km", (0.0, 0.0))
    phase_gradient = s.pair("phase_gradient_deg_per_km", (0.0, 0.0))
    reference = s.position("reference") if s.has("reference") else None
    if reference is None and (any(amplitude_gradient) or any(phase_gradient)):
        raise ConfigError(f"{s.path('reference')}: missing (the tide's gradients are measured from it)")
    return Tide(
        major_mps=major,
        minor_mps=minor,
        major_axis_deg=s.number("major_axis_deg", 0.0),
        phase_deg=s.number("phase_deg", 0.0),
        period_s=s.number("period_s", M2_PERIOD_S, positive=True),
        epoch_s=s.epoch("epoch"),
        reference=reference,
        amplitude_gradient_per_km=amplitude_gradient,
        phase_gradient_deg_per_km=phase_gradient,
    )


def _jet(s: _Settings) -> FlowField:
    return Jet(
        center=s.position("center"),
        toward_deg=s.number("toward_deg"),
        peak_mps=s.number("peak_mps"),
        width_m=s.number("width_m", positive=True),
        profile=s.choice("profile", ("sech2", "gaussian"), "sech2"),
    )


def _rankine(s: _Settings) -> FlowField:
    return RankineVortex(
        center=s.position("center"),
        core_radius_m=s.number("core_radius_m", positive=True),
        max_speed_mps=s.number("max_speed_mps", low=0.0),
        clockwise=s.choice("rotation", ("counterclockwise", "clockwise"), "counterclockwise") == "clockwise",
    )


def _double_gyre(s: _Settings) -> FlowField:
    lat_min, lat_max, lon_min, lon_max = s.box()
    return DoubleGyre(
        lat_min, lat_max, lon_min, lon_max,
        speed_mps=s.number("speed_mps"),
        epsilon=s.number("epsilon", 0.25, low=0.0, high=0.5),
        period_s=s.number("period_s", M2_PERIOD_S, positive=True),
        epoch_s=s.epoch("epoch"),
    )


def _sum(s: _Settings) -> FlowField:
    fields = s.raw("fields")
    if isinstance(fields, (str, bytes, Mapping)) or not isinstance(fields, (list, tuple)) or not fields:
        raise ConfigError(f"{s.path('fields')}: expected a non-empty list of flows, got {_show(fields)}")
    return Sum(tuple(flow_from_spec(f, f"{s.path('fields')}[{i}]") for i, f in enumerate(fields)))


def _bounded(s: _Settings) -> FlowField:
    lat_min, lat_max, lon_min, lon_max = s.box()
    return Bounded(flow_from_spec(s.raw("field"), s.path("field")), lat_min, lat_max, lon_min, lon_max)


_BOX = ("lat_min", "lat_max", "lon_min", "lon_max")
_BUILDERS: dict[str, tuple[tuple[str, ...], Callable[[_Settings], FlowField]]] = {
    "uniform": (("u_mps", "v_mps", "u", "v", "speed_mps", "toward_deg"), _uniform),
    "tide": (("major_mps", "minor_mps", "major_axis_deg", "phase_deg", "period_s", "epoch", "reference",
              "amplitude_gradient_per_km", "phase_gradient_deg_per_km"), _tide),
    "jet": (("center", "toward_deg", "peak_mps", "width_m", "profile"), _jet),
    "rankine_vortex": (("center", "core_radius_m", "max_speed_mps", "rotation"), _rankine),
    "double_gyre": (_BOX + ("speed_mps", "epsilon", "period_s", "epoch"), _double_gyre),
    "sum": (("fields",), _sum),
    "bounded": (("field",) + _BOX, _bounded),
}
FLOW_TYPES = tuple(_BUILDERS)


def flow_from_spec(spec: Mapping[str, Any], where: str = "flow") -> FlowField:
    """The flow field a configuration mapping describes (see the module docstring for the keys)."""
    if not isinstance(spec, Mapping):
        raise ConfigError(f"{where}: expected a mapping with a 'type', got {_show(spec)}")
    kind = spec.get("type", _MISSING)
    if kind is _MISSING:
        raise ConfigError(f"{where}.type: missing (one of: {', '.join(FLOW_TYPES)})")
    if not isinstance(kind, str) or kind not in _BUILDERS:
        raise ConfigError(f"{where}.type: unknown flow type {_show(kind)} (expected one of: {', '.join(FLOW_TYPES)})")
    allowed, build = _BUILDERS[kind]
    return build(_Settings(spec, where, allowed))
