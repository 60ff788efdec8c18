"""A tidal current ellipse (M2 by default) whose size and timing may change across the region.

At phase angle θ = ω(t − epoch) − phase the current is major·cos θ along the
major axis plus minor·sin θ along the axis 90° counter-clockwise from it. So at
θ = 0 the current flows toward `major_axis_deg` at full strength, and the tip
of the current vector turns counter-clockwise when `minor_mps` > 0, clockwise
when < 0 (the usual tidal-ellipse sign convention); minor = 0 is a rectilinear
tide, |minor| = major a rotary one.

Spatial variation, kept deliberately simple: with x, y the km east and north
of `reference`, both axes are scaled by max(0, 1 + gx·x + gy·y) with
(gx, gy) = `amplitude_gradient_per_km` (fraction per km), and the phase lag
grows by px·x + py·y degrees with (px, py) = `phase_gradient_deg_per_km`
(a progressive tide travels toward increasing phase lag).

`TidalStream` is any flow pattern turning with the same phase angle (a jet through a strait that
floods and ebbs).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.flow.analytic import broadcast_points, ok_sample, unit_vector
from engine.flow.base import FlowField, FlowSample
from engine.geo import LocalFrame

M2_PERIOD_S = 12.42 * 3600.0


def phase_angle(t, epoch_s: float, period_s: float, phase_deg):
    """The tide's phase angle (radians) at POSIX time(s) t: 2π(t − epoch)/period − phase."""
    return 2.0 * np.pi * (t - epoch_s) / period_s - np.radians(phase_deg)


@dataclass(frozen=True)
class Tide:
    major_mps: float
    minor_mps: float = 0.0
    major_axis_deg: float = 0.0        # true bearing the current flows toward at θ = 0
    phase_deg: float = 0.0             # phase lag at `reference`
    period_s: float = M2_PERIOD_S
    epoch_s: float = 0.0               # POSIX seconds at which θ = −phase at `reference`
    reference: tuple[float, float] | None = None   # (lat, lon) the gradients are measured from
    amplitude_gradient_per_km: tuple[float, float] = (0.0, 0.0)   # (east, north), fraction per km
    phase_gradient_deg_per_km: tuple[float, float] = (0.0, 0.0)   # (east, north), degrees per km

    def __post_init__(self):
        object.__setattr__(self, "amplitude_gradient_per_km", tuple(map(float, self.amplitude_gradient_per_km)))
        object.__setattr__(self, "phase_gradient_deg_per_km", tuple(map(float, self.phase_gradient_deg_per_km)))
        if self.reference is not None:
            object.__setattr__(self, "reference", tuple(map(float, self.reference)))
        if not self.period_s > 0:
            raise ValueError("tide period_s must be positive")
        if abs(self.minor_mps) > self.major_mps:
            raise ValueError("tide |minor_mps| must not exceed major_mps")
        if self.reference is None and (any(self.amplitude_gradient_per_km) or any(self.phase_gradient_deg_per_km)):
            raise ValueError("tide gradients need a reference point")
        # its frame and axis, once: a planner samples the field tens of thousands of times
        object.__setattr__(self, "_frame", LocalFrame(*self.reference) if self.reference is not None else None)
        object.__setattr__(self, "_axis", unit_vector(self.major_axis_deg))

    def velocity(self, lat, lon, t) -> FlowSample:
        lat, lon, t = broadcast_points(lat, lon, t)
        scale, phase_deg = 1.0, self.phase_deg
        if self.reference is not None:
            x_m, y_m = self._frame.to_xy(lat, lon)
            xk, yk = x_m / 1000.0, y_m / 1000.0
            gx, gy = self.amplitude_gradient_per_km
            px, py = self.phase_gradient_deg_per_km
            scale = np.maximum(0.0, 1.0 + gx * xk + gy * yk)
            phase_deg = self.phase_deg + px * xk + py * yk
        theta = phase_angle(t, self.epoch_s, self.period_s, phase_deg)
        along = scale * self.major_mps * np.cos(theta)
        across = scale * self.minor_mps * np.sin(theta)
        e, n = self._axis
        # the minor axis is the major axis turned 90° counter-clockwise: (−n, e)
        return ok_sample(along * e - across * n, along * n + across * e)


@dataclass(frozen=True)
class TidalStream:
    """`field`'s current flooding and ebbing: its value times cos(2π(t − epoch)/period − phase).

    A tidal stream that keeps its pattern and turns with the tide: e.g. a jet through a strait,
    flowing one way at full strength at phase 0, slack a quarter period later, then the other
    way. Where `field` is still (beyond the strait) the water stays slack whatever the tide.
    """

    field: FlowField
    period_s: float
    epoch_s: float = 0.0
    phase_deg: float = 0.0

    def __post_init__(self):
        if not self.period_s > 0:
            raise ValueError("tidal stream period_s must be positive")

    def velocity(self, lat, lon, t) -> FlowSample:
        lat, lon, t = broadcast_points(lat, lon, t)
        s = self.field.velocity(lat, lon, t)
        turn = np.cos(phase_angle(t, self.epoch_s, self.period_s, self.phase_deg))
        return FlowSample(u=s.u * turn, v=s.v * turn, status=s.status, forecast=s.forecast)
