"""A forecast has a life: when it was issued, the span it is valid for, which files it came from.

Every field read from forecast files carries a `Forecast` (its `forecast` attribute,
and on every `FlowSample` it returns), so a plan can say which forecast it used and
the gate can refuse one that is too old. Outside the valid span `velocity` says
`OUT_OF_TIME`, never a value.

`Timeline` joins the records of several files (forecast cycles) on one time axis:
where two cycles overlap the newest issued wins; between two records further apart
than the records usually are (a missing cycle) there is no data, never a blend
across the hole. `bracket(t)` gives each time its two records and the weight of the
second (linear interpolation in time).

`FrameCache` keeps the most recently used records in memory and reads the others on
demand, so a forecast longer than memory is read lazily, one record at a time.
"""
from __future__ import annotations

import threading
from collections import OrderedDict
from dataclasses import dataclass
from datetime import datetime
from typing import Callable, Sequence

import numpy as np

from engine.flow.base import FlowSample, FlowStatus, status_name
from engine.utc import from_epoch_s, utc_iso

# Records further apart than this many times the usual spacing leave a hole between them.
MAX_GAP_FACTOR = 1.5


class ForecastError(ValueError):
    """A forecast file GENIoS must not navigate on: one line naming the file and why."""


@dataclass(frozen=True)
class Forecast:
    """Which forecast a value came from: issued at `issued_s`, valid from..until (POSIX seconds)."""

    source: str                 # what it is, e.g. "ADCIRC fort.64.nc (2 files)"
    issued_s: float
    valid_from_s: float
    valid_until_s: float
    files: tuple[str, ...] = ()

    @property
    def issued(self) -> datetime:
        return from_epoch_s(self.issued_s)

    def age_s(self, now_s: float) -> float:
        return float(now_s) - self.issued_s

    def covers(self, t_s: float) -> bool:
        return self.valid_from_s <= float(t_s) <= self.valid_until_s

    def describe(self) -> dict:
        """For the journal (a plan's details) and `genios engine status`."""
        return {"source": self.source, "issued": utc_iso(from_epoch_s(self.issued_s)),
                "valid_from": utc_iso(from_epoch_s(self.valid_from_s)),
                "valid_until": utc_iso(from_epoch_s(self.valid_until_s)),
                "files": list(self.files)}


def forecast_of(flow) -> Forecast | None:
    """The forecast a flow field was read from (None for analytic fields)."""
    return getattr(flow, "forecast", None)


def forecast_facts(flow) -> dict | None:
    """What the gate (`engine.checks.gate.forecast_problem`) judges of a flow: None for analytic fields,
    else its source, issue time and end of span (issued None: no forecast could be read)."""
    info, missing = forecast_of(flow), getattr(flow, "problem", None)
    if info is None:
        return None if missing is None else {"source": missing, "issued": None, "valid_until": None}
    return {"source": info.source, "issued": info.issued, "valid_until": from_epoch_s(info.valid_until_s)}


def forecast_at(flow, lat: float, lon: float, when: datetime) -> dict | None:
    """What a forecast read from files says at one place and time, for `engine.checks.plausibility.ForecastAtGlider`:
    its life and the value there (None for analytic fields, and when no forecast could be read)."""
    info = forecast_of(flow)
    if info is None:
        return None
    s = flow.velocity(float(lat), float(lon), when.timestamp())
    return {"source": info.source, "issued": info.issued, "valid_from": from_epoch_s(info.valid_from_s),
            "valid_until": from_epoch_s(info.valid_until_s), "u_mps": float(np.ravel(s.u)[0]),
            "v_mps": float(np.ravel(s.v)[0]), "status": status_name(np.ravel(s.status)[0]),
            "cycles": max(1, len(info.files))}


def fetch_state(flow) -> dict | None:
    """What the fetch behind a configured flow is doing (engine.flow.fetch: a fetched folder, or GliADCIRC over
    one), for the heartbeat; None when nothing is fetched."""
    while flow is not None:
        state = getattr(flow, "fetch_state", None)
        if callable(state):
            return state()
        flow = getattr(flow, "model", None)
    return None


def current_field(flow):
    """The field to plan on now: a forecast-folder watcher's newest cycle, or the field itself.

    The cycle calls this before each plan, so a new forecast cycle dropped into the
    watched folder is used from the next plan on, without a restart.
    """
    current = getattr(flow, "current", None)
    return current() if callable(current) else flow


@dataclass(frozen=True)
class Cycle:
    """One file's records: their times (POSIX s, increasing) and the file's issue time."""

    name: str
    issued_s: float
    times_s: np.ndarray


class Timeline:
    """The joined time axis of several cycles; record j is (cycle[j], index in that cycle)."""

    def __init__(self, cycles: Sequence[Cycle]):
        if not cycles:
            raise ValueError("a forecast needs at least one file")
        # newest issued first: a record of an older cycle is kept only outside every newer span
        ranked = sorted(range(len(cycles)), key=lambda i: (cycles[i].issued_s, i), reverse=True)
        taken: list[tuple[float, int, int]] = []
        spans: list[tuple[float, float]] = []
        for c in ranked:
            times = np.asarray(cycles[c].times_s, dtype=float)
            for k, t in enumerate(times):
                if not any(lo <= t <= hi for lo, hi in spans):
                    taken.append((float(t), c, k))
            spans.append((float(times[0]), float(times[-1])))
        taken.sort()
        self.times_s = np.array([t for t, _, _ in taken])
        self.cycle = np.array([c for _, c, _ in taken], dtype=np.int64)
        self.index = np.array([k for _, _, k in taken], dtype=np.int64)
        self.cycles = tuple(cycles)
        steps = np.diff(self.times_s)
        self.max_gap_s = float(MAX_GAP_FACTOR * np.median(steps)) if steps.size else 0.0

    @property
    def start_s(self) -> float:
        return float(self.times_s[0])

    @property
    def end_s(self) -> float:
        return float(self.times_s[-1])

    def bracket(self, t_s):
        """(j0, j1, weight of j1, in_span, hole) per time: value = (1-w)·rec[j0] + w·rec[j1]."""
        t = np.asarray(t_s, dtype=float)
        times = self.times_s
        in_span = (t >= times[0]) & (t <= times[-1])
        if times.size == 1:
            zero = np.zeros(t.shape, dtype=np.int64)
            return zero, zero, np.zeros(t.shape), in_span, np.zeros(t.shape, dtype=bool)
        j1 = np.clip(np.searchsorted(times, t, side="right"), 1, times.size - 1)
        j0 = j1 - 1
        dt = times[j1] - times[j0]
        w = np.clip((t - times[j0]) / dt, 0.0, 1.0)
        hole = (dt > self.max_gap_s) & (w > 0.0) & (w < 1.0)
        return j0, j1, w, in_span, hole


def statuses(timeline: "Timeline", t_s, inside):
    """(status, j0, j1, w): OUTSIDE off the field, OUT_OF_TIME outside the span, NO_DATA in a hole,
    else OK; with each time's two records and the weight of the second (Timeline.bracket)."""
    status = np.where(inside, FlowStatus.OK, FlowStatus.OUTSIDE).astype(np.int8)
    j0, j1, w, in_span, hole = timeline.bracket(t_s)
    status[inside & ~in_span] = FlowStatus.OUT_OF_TIME
    status[inside & in_span & hole] = FlowStatus.NO_DATA
    return status, j0, j1, w


def interpolated_sample(u, v, status, good, uu, vv, shape, forecast):
    """A forecast reader's sample: the values interpolated at the `good` points (`uu`, `vv`) put in, any of them
    not finite (land, a dry node, a fill value) marked NO_DATA, everything shaped as the points asked."""
    u[good], v[good] = uu, vv
    missing = good[~(np.isfinite(uu) & np.isfinite(vv))]
    status[missing] = FlowStatus.NO_DATA
    u[missing] = v[missing] = np.nan
    return FlowSample(u=u.reshape(shape), v=v.reshape(shape), status=status.reshape(shape), forecast=forecast)


class FrameCache:
    """The last `capacity` records read, least recently used dropped first; thread-safe."""

    def __init__(self, read: Callable[[int], object], capacity: int):
        self._read = read
        self.capacity = max(2, int(capacity))
        self._frames: OrderedDict[int, object] = OrderedDict()
        self._lock = threading.Lock()
        self.reads = 0

    def get(self, j: int):
        with self._lock:
            frame = self._frames.get(j)
            if frame is not None:
                self._frames.move_to_end(j)
                return frame
        frame = self._read(j)   # outside the lock: reading a record may take a while
        with self._lock:
            self.reads += 1
            self._frames[j] = frame
            self._frames.move_to_end(j)
            while len(self._frames) > self.capacity:
                self._frames.popitem(last=False)
        return frame

    @property
    def nbytes(self) -> int:
        with self._lock:
            return sum(sum(a.nbytes for a in f) if isinstance(f, tuple) else f.nbytes for f in self._frames.values())

