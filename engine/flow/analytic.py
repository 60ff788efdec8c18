"""Analytic flow fields with known answers: for tests, verification and the simulator.

Each field is a small frozen dataclass whose `velocity(lat, lon, t)` broadcasts
its arguments (decimal degrees, POSIX seconds) and returns east/north velocity
in m/s. Geometry is done in metres on a `LocalFrame` about the field's own
reference point, so a field means the same thing at any latitude. The rotary
tide lives in `engine.flow.tide`; `engine.flow.spec` builds any of them from a
configuration mapping.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from engine.flow.base import FlowField, FlowSample, FlowStatus, to_epoch_s
from engine.geo import LocalFrame

_OK = int(FlowStatus.OK)   # read once: a planner sums its fields per sub-step


def broadcast_points(lat, lon, t):
    """lat, lon, t as float arrays of one broadcast shape (t may be datetimes)."""
    if (type(lat) is np.ndarray and type(lon) is np.ndarray and type(t) is np.ndarray
            and lat.dtype == lon.dtype == t.dtype == np.float64 and lat.shape == lon.shape == t.shape):
        return lat, lon, t    # already so (a sum's parts, a path's sweep): as np.broadcast_arrays gives them
    return np.broadcast_arrays(
        np.asarray(lat, dtype=float), np.asarray(lon, dtype=float), to_epoch_s(t)
    )


def ok_sample(u, v) -> FlowSample:
    u = np.asarray(u, dtype=float)
    return FlowSample(u=u, v=np.asarray(v, dtype=float), status=np.zeros(u.shape, dtype=np.int8))


def unit_vector(bearing_deg: float) -> tuple[float, float]:
    """(east, north) components of a unit vector along a true bearing."""
    b = np.radians(bearing_deg)
    return float(np.sin(b)), float(np.cos(b))


@dataclass(frozen=True)
class Uniform:
    """The same current everywhere, always: Zermelo's closed-form case."""

    u_mps: float
    v_mps: float

    @classmethod
    def toward(cls, speed_mps: float, toward_deg: float) -> "Uniform":
        """A current of `speed_mps` flowing toward the true bearing `toward_deg`."""
        e, n = unit_vector(toward_deg)
        return cls(speed_mps * e, speed_mps * n)

    def velocity(self, lat, lon, t) -> FlowSample:
        lat, _, _ = broadcast_points(lat, lon, t)
        return ok_sample(np.full(lat.shape, self.u_mps), np.full(lat.shape, self.v_mps))


@dataclass(frozen=True)
class Jet:
    """A straight jet through `center` flowing toward `toward_deg`.

    Speed across the axis at distance d: peak·sech²(d/width) ("sech2") or
    peak·exp(-(d/width)²) ("gaussian"); the same everywhere along the axis.
    """

    center: tuple[float, float]  # (lat, lon) of a point on the axis
    toward_deg: float
    peak_mps: float
    width_m: float
    profile: str = "sech2"

    def __post_init__(self):
        if self.profile not in ("sech2", "gaussian"):
            raise ValueError(f"jet profile must be 'sech2' or 'gaussian', not {self.profile!r}")
        if not self.width_m > 0:
            raise ValueError("jet width_m must be positive")
        # its frame and direction, once: a planner samples the field tens of thousands of times
        object.__setattr__(self, "_frame", LocalFrame(*self.center))
        object.__setattr__(self, "_unit", unit_vector(self.toward_deg))

    def speed_at(self, cross_m):
        """Jet speed (m/s) at a signed distance `cross_m` from the axis."""
        q = np.asarray(cross_m, dtype=float) / self.width_m
        if self.profile == "sech2":
            return self.peak_mps / np.cosh(q) ** 2
        return self.peak_mps * np.exp(-q * q)

    def velocity(self, lat, lon, t) -> FlowSample:
        lat, lon, _ = broadcast_points(lat, lon, t)
        x, y = self._frame.to_xy(lat, lon)
        e, n = self._unit
        speed = self.speed_at(x * n - y * e)  # distance to the right of the flow
        return ok_sample(speed * e, speed * n)


@dataclass(frozen=True)
class RankineVortex:
    """Solid-body rotation inside `core_radius_m`, speed falling as 1/r outside.

    The azimuthal speed peaks at `max_speed_mps` on the core radius. Rotation is
    counter-clockwise (cyclonic in the northern hemisphere) unless `clockwise`.
    """

    center: tuple[float, float]  # (lat, lon)
    core_radius_m: float
    max_speed_mps: float
    clockwise: bool = False

    def __post_init__(self):
        if not self.core_radius_m > 0:
            raise ValueError("vortex core_radius_m must be positive")

    def velocity(self, lat, lon, t) -> FlowSample:
        lat, lon, _ = broadcast_points(lat, lon, t)
        x, y = LocalFrame(*self.center).to_xy(lat, lon)
        r = np.hypot(x, y)
        rc = self.core_radius_m
        # speed / r, finite at the centre: V/rc inside, V·rc/r² outside
        with np.errstate(divide="ignore", invalid="ignore"):
            omega = np.where(r <= rc, self.max_speed_mps / rc, self.max_speed_mps * rc / (r * r))
        if self.clockwise:
            omega = -omega
        return ok_sample(-omega * y, omega * x)


@dataclass(frozen=True)
class DoubleGyre:
    """The time-periodic double gyre (Shadden, Lekien & Marsden 2005) fitted to a lat/lon box.

    The box maps to the classic domain x in [0, 2] (west to east), y in [0, 1]
    (south to north). Stream function S·(Ly/π)·sin(π f(x,t))·sin(π y) with
    f = ε sin(ωt) x² + (1 − 2ε sin(ωt)) x, ω = 2π/period, t from `epoch_s`; so the
    flow is divergence-free in metres, the velocity normal to every wall is zero,
    and `speed_mps` is the peak east-west speed (at ε = 0). OUTSIDE beyond the box.
    """

    lat_min: float
    lat_max: float
    lon_min: float
    lon_max: float
    speed_mps: float
    epsilon: float = 0.25
    period_s: float = 12.42 * 3600.0
    epoch_s: float = 0.0

    def __post_init__(self):
        if not (self.lat_min < self.lat_max and self.lon_min < self.lon_max):
            raise ValueError("double gyre box needs lat_min < lat_max and lon_min < lon_max")
        if not self.period_s > 0:
            raise ValueError("double gyre period_s must be positive")

    def velocity(self, lat, lon, t) -> FlowSample:
        lat, lon, t = broadcast_points(lat, lon, t)
        frame = LocalFrame(0.5 * (self.lat_min + self.lat_max), 0.5 * (self.lon_min + self.lon_max))
        width_m = frame.to_xy(self.lat_min, self.lon_max)[0] - frame.to_xy(self.lat_min, self.lon_min)[0]
        height_m = frame.to_xy(self.lat_max, self.lon_min)[1] - frame.to_xy(self.lat_min, self.lon_min)[1]
        x = 2.0 * (lon - self.lon_min) / (self.lon_max - self.lon_min)
        y = (lat - self.lat_min) / (self.lat_max - self.lat_min)
        wobble = self.epsilon * np.sin(2.0 * np.pi * (t - self.epoch_s) / self.period_s)
        f = wobble * x * x + (1.0 - 2.0 * wobble) * x
        dfdx = 2.0 * wobble * x + 1.0 - 2.0 * wobble
        u = -self.speed_mps * np.sin(np.pi * f) * np.cos(np.pi * y)
        v = self.speed_mps * (2.0 * height_m / width_m) * np.cos(np.pi * f) * np.sin(np.pi * y) * dfdx
        inside = (x >= 0.0) & (x <= 2.0) & (y >= 0.0) & (y <= 1.0)
        return FlowSample(
            u=np.where(inside, u, np.nan),
            v=np.where(inside, v, np.nan),
            status=np.where(inside, FlowStatus.OK, FlowStatus.OUTSIDE).astype(np.int8),
        )


@dataclass(frozen=True)
class Sum:
    """Adds its fields' velocities; a point's status is the worst (highest) of its parts'."""

    fields: tuple[FlowField, ...]

    def __post_init__(self):
        object.__setattr__(self, "fields", tuple(self.fields))
        if not self.fields:
            raise ValueError("a Sum needs at least one field")

    def velocity(self, lat, lon, t) -> FlowSample:
        lat, lon, t = broadcast_points(lat, lon, t)   # once for all the parts
        samples = [f.velocity(lat, lon, t) for f in self.fields]
        u = samples[0].u + sum(s.u for s in samples[1:])
        v = samples[0].v + sum(s.v for s in samples[1:])
        status = np.asarray(samples[0].status)
        for s in samples[1:]:     # the worst; a planner sums its fields per sub-step: no stacked copy
            status = np.maximum(status, s.status)
        status = status.astype(np.int8, copy=False)
        forecast = next((s.forecast for s in samples if s.forecast is not None), None)
        if not status.any():      # all OK (most samples): nothing to blank
            return FlowSample(u=u, v=v, status=status, forecast=forecast)
        bad = status != _OK
        return FlowSample(u=np.where(bad, np.nan, u), v=np.where(bad, np.nan, v), status=status, forecast=forecast)

    @property
    def forecast(self):
        """The forecast of the first part read from files (a model plus a correction), if any."""
        return next((f.forecast for f in self.fields if getattr(f, "forecast", None) is not None), None)


@dataclass(frozen=True)
class Late:
    """`field` running `by_s` late: its value at t is the field's at t - by_s. A forecast whose timing is off (the
    ocean does a day earlier what the forecast says), for simulations; what it says of itself (issued, valid
    from, until) is the field's moved by the same amount."""

    field: FlowField
    by_s: float

    def velocity(self, lat, lon, t) -> FlowSample:
        lat, lon, t = broadcast_points(lat, lon, t)
        s = self.field.velocity(lat, lon, t - self.by_s)
        return FlowSample(u=s.u, v=s.v, status=s.status, forecast=self.forecast if s.forecast is not None else None)

    @property
    def forecast(self):
        inner = getattr(self.field, "forecast", None)
        if inner is None:
            return None
        return replace(inner, source=f"{inner.source}, {self.by_s / 3600:g} h late",
                       issued_s=inner.issued_s + self.by_s, valid_from_s=inner.valid_from_s + self.by_s,
                       valid_until_s=inner.valid_until_s + self.by_s)


@dataclass(frozen=True)
class Bounded:
    """`field` inside a lat/lon box (edges included), OUTSIDE beyond it."""

    field: FlowField
    lat_min: float
    lat_max: float
    lon_min: float
    lon_max: float

    def velocity(self, lat, lon, t) -> FlowSample:
        lat, lon, t = broadcast_points(lat, lon, t)
        inner = self.field.velocity(lat, lon, t)
        inside = (lat >= self.lat_min) & (lat <= self.lat_max) & (lon >= self.lon_min) & (lon <= self.lon_max)
        status = np.where(inside, inner.status, FlowStatus.OUTSIDE).astype(np.int8)
        ok = status == FlowStatus.OK
        return FlowSample(u=np.where(ok, inner.u, np.nan), v=np.where(ok, inner.v, np.nan), status=status,
                          forecast=inner.forecast)

    @property
    def forecast(self):
        return getattr(self.field, "forecast", None)
