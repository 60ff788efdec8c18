"""The forecast's largest currents over the A* grid and horizon: what the search's bounds are made of.

The search (`engine.gplan.astar`) bounds how fast a route or an edge can make good along a
direction by the largest current component along it. The scan finds those on about
FLOW_SCAN_NODES x FLOW_SCAN_NODES of the grid's nodes every FLOW_SCAN_STEP_S over the
horizon (`Scan`), and the search adds margins for what falls between them.

Sampled (`scan_sampled`), that is every node at every time: 2.2 M flow samples and 0.16 s
over the jet crossing's 20 days. But a forecast that is a sum of parts the same
everywhere (a tide without gradients) and parts the same at all times (a jet, an eddy)
is U(t) + N(x), and then each largest is U's at that time plus N's largest anywhere, to
rounding (`scan_split`): U sampled at one node over the horizon and N on the nodes once. Which
parts are which is probed as `_Search._is_steady` probes the whole forecast (`split_parts`,
`probe_times`): to the bit, statuses too, at the same golden-ratio times. A part that varies
in both, or a sample that is not OK, and the forecast is sampled everywhere.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from engine.flow.analytic import Sum
from engine.flow.base import FlowField, FlowStatus
from engine.glider.flow_frame import FlowInFrame
from engine.geo import LocalFrame

FLOW_SCAN_NODES = 48        # the largest current is looked for on this many nodes a side ...
FLOW_SCAN_STEP_S = 1800.0   # ... every half hour over the horizon
FLOW_SCAN_BATCH = 250_000   # flow samples per call while looking for it
STEADY_PROBES = 16          # times across the horizon a forecast (or a part of it) is compared with the start's

_R = math.sqrt(0.5)
# east, then every 45 degrees counter-clockwise (`astar._between_octants`)
OCTANTS = np.array([[1.0, 0.0], [_R, _R], [0.0, 1.0], [-_R, _R], [-1.0, 0.0], [-_R, -_R], [0.0, -1.0], [_R, -_R]])


@dataclass(frozen=True)
class Scan:
    """The scan's largest currents (m/s) along `d`, the unit direction from the start to the target."""

    d: tuple[float, float]
    times: np.ndarray          # the scan's times (POSIX s)
    largest: float             # the largest current anywhere at any time
    along: np.ndarray          # per scan node, its largest component along d over the horizon
    toward: np.ndarray         # per time, the largest component along d anywhere
    spread: np.ndarray         # per time, that less the smallest
    octants: np.ndarray | None  # (time, 8): the largest along each OCTANTS direction anywhere (None: not asked)
    first: tuple[np.ndarray, np.ndarray]   # (u, v) at every scan node at the first time
    # U(t) + N(x) (`scan_split`): (U's u, v at every time, N's u, v at every scan node); None when sampled
    split: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None


def probe_times(t0: float, t_end: float) -> np.ndarray:
    """STEADY_PROBES times spread over (t0, t_end] by the golden ratio, and t_end: no period of a tide or a
    forecast's records lands on all of them."""
    times = t0 + (t_end - t0) * ((np.arange(1, STEADY_PROBES + 1) * 0.6180339887498949) % 1.0)
    return np.append(times, t_end)


def scan_sampled(flow: FlowInFrame, x, y, times, d, octants: bool) -> Scan:
    """The scan by sampling `flow` at every node (x, y) at every time."""
    per = max(1, FLOW_SCAN_BATCH // x.size)
    largest = 0.0                      # squared
    along = np.full(x.size, -np.inf)
    toward_t, spread_t, octant_t, first = [], [], [], None
    for a in range(0, times.size, per):
        tt = times[a:a + per]
        u, v, _ = flow.sample(np.tile(x, tt.size), np.tile(y, tt.size), np.repeat(tt, x.size))
        u, v = u.reshape(tt.size, x.size), v.reshape(tt.size, x.size)
        if first is None:
            first = (u[0].copy(), v[0].copy())
        largest = max(largest, float(np.max(u * u + v * v)))
        toward = u * d[0] + v * d[1]
        along = np.maximum(along, np.max(toward, axis=0))
        toward_t.append(np.max(toward, axis=1))
        spread_t.append(toward_t[-1] - np.min(toward, axis=1))
        if octants:
            diag, anti = (u + v) * _R, (v - u) * _R
            octant_t.append(np.stack([u.max(1), diag.max(1), v.max(1), anti.max(1), -u.min(1), -diag.min(1),
                                      -v.min(1), -anti.min(1)], axis=1))
    return Scan(d, times, math.sqrt(largest), along, np.concatenate(toward_t), np.concatenate(spread_t),
                np.concatenate(octant_t) if octants else None, first)


def split_parts(flow: FlowField, frame: LocalFrame, x, y, t0: float, probes) -> tuple[list, list] | None:
    """`flow`'s parts (a `Sum`'s fields, nested sums flattened) as (the same everywhere, the same at all times),
    each a FlowInFrame, judged on the scan's nodes at t0 and `probes`; None when a part is neither (or the
    forecast has only one part: nothing to split)."""
    parts = _parts(flow)
    if len(parts) < 2:
        return None
    times = np.append(t0, probes)
    uniform, steady = [], []
    for part in parts:
        inframe = FlowInFrame(part, frame)
        u, v, s = (a.reshape(times.size, x.size) for a in
                   inframe.sample(np.tile(x, times.size), np.tile(y, times.size), np.repeat(times, x.size)))
        if all(np.array_equal(a, a[:1].repeat(times.size, axis=0)) for a in (u, v, s)):
            steady.append(inframe)
        elif all(np.array_equal(a, a[:, :1].repeat(x.size, axis=1)) for a in (u, v, s)):
            uniform.append(inframe)
        else:
            return None
    return uniform, steady


def scan_split(uniform, steady, x, y, times, d, octants: bool) -> Scan | None:
    """The scan of U(t) + N(x), U the sum of the `uniform` parts sampled at the first node at every time, N of the
    `steady` ones at every node at the first time; None when a sample is not OK (there the whole forecast is
    zero, not the sum of its parts: sample it)."""
    uu, uv = _summed(uniform, np.full(times.size, x[0]), np.full(times.size, y[0]), times)
    nu, nv = _summed(steady, x, y, np.full(x.size, times[0]))
    if uu is None or nu is None:
        return None
    n_toward, u_toward = nu * d[0] + nv * d[1], uu * d[0] + uv * d[1]
    most, least = float(np.max(n_toward)), float(np.min(n_toward))
    octant_t = None
    if octants:
        n_most = np.max(OCTANTS @ np.stack([nu, nv]), axis=1)                       # (8,)
        octant_t = (np.stack([uu, uv], axis=1) @ OCTANTS.T) + n_most[None, :]       # (time, 8)
    return Scan(d, times, _largest_sum(nu, nv, uu, uv), n_toward + float(np.max(u_toward)), u_toward + most,
                np.full(times.size, most - least), octant_t, (nu + uu[0], nv + uv[0]), (uu, uv, nu, nv))


def _parts(flow) -> list:
    if isinstance(flow, Sum):
        return [p for f in flow.fields for p in _parts(f)]
    return [flow]


def _summed(parts, x, y, t):
    """The parts' summed (u, v) at (x, y, t): zeros when there are none, None when a sample is not OK."""
    u, v = np.zeros(x.size), np.zeros(x.size)
    for part in parts:
        pu, pv, status = part.sample(x, y, t)
        if np.any(status != FlowStatus.OK):
            return None, None
        u, v = u + pu, v + pv
    return u, v


def _largest_sum(nu, nv, uu, uv) -> float:
    """max over nodes and times of |N(x) + U(t)|: |N|² + 2 N.U + |U|², every node against every time (compiled:
    engine.gplan.kernels, imported here only when a search scans)."""
    from engine.gplan import kernels

    f = np.ascontiguousarray
    return math.sqrt(max(kernels.largest_sum_squared(f(nu, dtype=float), f(nv, dtype=float), f(uu, dtype=float),
                                                     f(uv, dtype=float)), 0.0))
