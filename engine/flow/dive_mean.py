"""A forecast averaged over a dive: like with like beside the glider's own estimate.

The glider's m_water_vx/vy is the mean current over its last dive (hours underwater),
not the current at the fix (docs/navigation.md section 5). Anything compared with it, or
subtracted from it, is the forecast averaged over the same dive: along the straight
line from the fix before the dive to the fix after it, over the dive's hours (from
the fix before plus the time at the surface, to the fix after).

`dives(estimates, fixes, ...)` pairs each journaled glider estimate with the fix
before it, giving a `Dive`; `dive_mean(flow, dive)` is the forecast's mean over it.
The flow comparison (engine.flow.compare, through `dive_samples`, to say why a dive
has no mean) and GliADCIRC (engine.flow.gliadcirc) both use them, so they compare the
same thing.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from datetime import datetime
from typing import Iterable, Sequence

import numpy as np

from engine.flow.base import FlowField, FlowSample, FlowStatus
from engine.utc import parse_utc

DIVE_SAMPLES = 24          # points averaged along each dive


@dataclass(frozen=True)
class Dive:
    """One dive that ended with a glider estimate: where and when it ran, and what the glider measured."""

    surfacing_id: int
    start_s: float           # when it dived (POSIX s): the fix before + the time at the surface
    end_s: float             # the fix that ended it
    start: tuple[float, float]   # the fix before (lat, lon)
    end: tuple[float, float]     # the fix after
    u_mps: float             # the glider's estimate over the dive (m_water_vx)
    v_mps: float             # (m_water_vy)

    @property
    def duration_s(self) -> float:
        return self.end_s - self.start_s


def _seconds(t) -> float:
    if isinstance(t, datetime):
        return t.timestamp()
    if isinstance(t, str):
        return parse_utc(t).timestamp()
    return float(t)


def _fix(row) -> tuple[int, float, float, float]:
    """(id, time s, lat, lon) of a surfacing: a journal SurfacingRow or a mapping with the same keys."""
    if isinstance(row, dict):
        return int(row["id"]), _seconds(row["fix_time"]), float(row["lat"]), float(row["lon"])
    return int(row.id), _seconds(row.fix_time), float(row.lat), float(row.lon)


def dives(estimates: Iterable[dict], fixes: Sequence, *, surface_time_s: float = 0.0,
          longest_dive_s: float | None = None) -> list[Dive]:
    """The dives behind the glider's estimates, oldest first.

    `estimates`: rows as `Journal.flow_estimates(glider, "glider")` gives them (time, lat,
    lon, u_mps, v_mps, surfacing_id). `fixes`: the glider's surfacings, oldest first
    (`Journal.surfacings(glider, rejected=False)`), so each estimate finds the fix
    before its own. An estimate whose surfacing is not among the fixes, the first fix
    (no dive before it on record), and a dive longer than `longest_dive_s` (surfacings
    missed in between: the path is unknown) give no dive.
    """
    rows = sorted((_fix(f) for f in fixes), key=lambda r: (r[1], r[0]))
    index = {r[0]: i for i, r in enumerate(rows)}
    out = []
    for e in estimates:
        i = index.get(int(e["surfacing_id"]))
        if not i:
            continue
        u, v = e.get("u_mps"), e.get("v_mps")
        if u is None or v is None or not (math.isfinite(u) and math.isfinite(v)):
            continue
        (_, tb, lab, lob), (sid, ta, laa, loa) = rows[i - 1], rows[i]
        t0 = tb + surface_time_s
        if not t0 < ta or (longest_dive_s is not None and ta - t0 > longest_dive_s):
            continue
        out.append(Dive(sid, t0, ta, (lab, lob), (laa, loa), float(u), float(v)))
    out.sort(key=lambda d: d.end_s)
    return out


def dive_mean(flow: FlowField, dive: Dive, samples: int = DIVE_SAMPLES) -> tuple[float, float]:
    """The flow's mean over the dive (the straight line fix to fix, over its hours); NaN where any of it has none."""
    return dive_means(flow, [dive], samples)[0]


def dive_means(flow: FlowField, dives_: Sequence[Dive], samples: int = DIVE_SAMPLES) -> list[tuple[float, float]]:
    """`dive_mean` of many dives in one call of the field (one read of a forecast's records)."""
    if not dives_:
        return []
    sample = dive_samples(flow, dives_, samples)
    ok = np.asarray(sample.status) == FlowStatus.OK
    u = np.where(ok.all(axis=1), np.mean(np.where(ok, sample.u, 0.0), axis=1), np.nan)
    v = np.where(ok.all(axis=1), np.mean(np.where(ok, sample.v, 0.0), axis=1), np.nan)
    return [(float(a), float(b)) for a, b in zip(u, v)]


def dive_samples(flow: FlowField, dives_: Sequence[Dive], samples: int = DIVE_SAMPLES) -> FlowSample:
    """The field at each dive's `samples` points (shape dives x samples): the means' raw values and statuses,
    for a caller that must say why a dive has no mean (the flow comparison)."""
    return flow.velocity(*dive_points(dives_, samples))


def dive_points(dives_: Sequence[Dive], samples: int = DIVE_SAMPLES) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(lat, lon, t) of the points a dive's mean is taken over (shape dives x samples): the straight line from
    the fix before to the fix after, evenly over the dive's hours, both ends included."""
    f = np.linspace(0.0, 1.0, samples)
    lat = np.array([d.start[0] + f * (d.end[0] - d.start[0]) for d in dives_]).reshape(-1, samples)
    lon = np.array([d.start[1] + f * (d.end[1] - d.start[1]) for d in dives_]).reshape(-1, samples)
    t = np.array([d.start_s + f * (d.end_s - d.start_s) for d in dives_]).reshape(-1, samples)
    return lat, lon, t
