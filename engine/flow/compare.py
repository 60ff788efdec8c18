"""The flow comparison for pilots: per surfacing, the glider's estimate beside ADCIRC and GliADCIRC.

docs/navigation.md section 5. For every surfacing, three depth-averaged currents over the
dive that ended there:

- the glider's own estimate (m_water_vx/vy: its mean over the dive; None when the
  dialog had none);
- the forecast ("adcirc": the model GliADCIRC corrects, labelled by what it is),
- GliADCIRC (the forecast plus the correction learned from the glider's estimates,
  as known when the dive began: a prediction, never a hindcast that saw the dive),

the last two averaged over the same dive (engine.flow.dive_mean: the straight line
from the fix before to the fix after, over the dive's hours). Each is split into
along-shore and cross-shore components (the glider's `coast_angle_deg`; north and east
when it is unset). A row is flagged (`warning`) when both the glider's estimate and
the prediction (GliADCIRC; the forecast where GliADCIRC has no value) are faster than
`flow_warning_mps` (0.3 m/s unless configured). Then GliADCIRC's prediction for the
next 12 h from the last fix (along the plan made from it, else at the fix), and the
dive-averaged error of each prediction against the glider.

This module is the one computation behind `genios flow compare`, the TUI's Flow
comparison pane (through the control socket's snapshot) and `genios report`'s flow
figure: pure functions of fixes, fields and settings (no journal, no clock).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from engine.flow.base import FlowField, FlowStatus, status_name
from engine.utc import from_epoch_s
from engine.flow.dive_mean import DIVE_SAMPLES, Dive, dive_points
from engine.flow.forecast import forecast_of
from engine.geo import along_across
from engine.utc import utc_iso

AHEAD_S = 12 * 3600.0          # GliADCIRC's prediction past the last fix (the paper's 12 h)
AHEAD_STEP_S = 1800.0          # one forecast point every 30 min
KNOWN_AFTER_S = 1.0            # GliADCIRC's correction over a dive: up to this long before its fix (whose
                               # estimate it must not see)

# Statuses of a row's prediction beside FlowStatus's names.
NO_DIVE = "no_dive"            # the first fix, or surfacings missed before it: the dive's path is unknown


@dataclass(frozen=True)
class Components:
    """The two directions the comparison is split into: along-shore and cross-shore (or north and east)."""

    first: str               # e.g. "along-shore (toward 30°)"
    second: str              # e.g. "cross-shore (toward 120°)"
    coast_angle_deg: float | None

    def split(self, u, v):
        """(first, second) components of east/north velocities (numbers or arrays)."""
        if self.coast_angle_deg is None:
            return np.asarray(v, dtype=float), np.asarray(u, dtype=float)
        return along_across(u, v, self.coast_angle_deg)


def components(coast_angle_deg: float | None) -> Components:
    if coast_angle_deg is None:
        return Components("north", "east", None)
    return Components(f"along-shore (toward {coast_angle_deg:g}°)",
                      f"cross-shore (toward {(coast_angle_deg + 90) % 360:g}°)", coast_angle_deg)


@dataclass(frozen=True)
class Fix:
    """A surfacing of the glider's track, and the glider's depth-averaged estimate there (None: none)."""

    surfacing_id: int
    time_s: float
    lat: float
    lon: float
    glider: tuple[float, float] | None = None


@dataclass(frozen=True)
class Value:
    """One current, east/north and along/cross (m/s); None where there is no value, with `why`."""

    u: float | None
    v: float | None
    along: float | None
    cross: float | None
    status: str = "ok"
    why: str = ""

    @property
    def ok(self) -> bool:
        return self.u is not None

    @property
    def speed(self) -> float | None:
        return None if self.u is None else math.hypot(self.u, self.v)

    def to_json(self) -> dict:
        out = {"u": _round(self.u), "v": _round(self.v), "along": _round(self.along), "cross": _round(self.cross),
               "status": self.status}
        if self.why:
            out["why"] = self.why
        return out


def _value(comp: Components, u: float, v: float) -> Value:
    along, cross = comp.split(u, v)
    return Value(float(u), float(v), float(along), float(cross))


def _none(status: str, why: str) -> Value:
    return Value(None, None, None, None, status, why)


@dataclass(frozen=True)
class Row:
    surfacing_id: int
    time_s: float            # the fix that ended the dive
    lat: float
    lon: float
    glider: Value | None     # None: the glider reported no estimate at this surfacing
    adcirc: Value
    gliadcirc: Value
    warning: bool

    def to_json(self) -> dict:
        return {"time": utc_iso(from_epoch_s(self.time_s)), "surfacing_id": self.surfacing_id,
                "lat": round(self.lat, 6), "lon": round(self.lon, 6),
                "glider": None if self.glider is None else self.glider.to_json(),
                "adcirc": self.adcirc.to_json(), "gliadcirc": self.gliadcirc.to_json(), "warning": self.warning}


@dataclass(frozen=True)
class AheadPoint:
    """A point of the next 12 h: the forecast and GliADCIRC's prediction where the glider is expected."""

    time_s: float
    lat: float
    lon: float
    adcirc: Value
    gliadcirc: Value
    fast: bool               # the prediction is faster than the warning threshold

    def to_json(self) -> dict:
        return {"time": utc_iso(from_epoch_s(self.time_s)), "lat": round(self.lat, 6), "lon": round(self.lon, 6),
                "adcirc": self.adcirc.to_json(), "gliadcirc": self.gliadcirc.to_json(), "fast": self.fast}


@dataclass(frozen=True)
class Error:
    """Mean absolute difference from the glider's estimate over the compared dives (m/s)."""

    speed: float | None      # mean |glider - prediction| (the vector difference)
    along: float | None
    cross: float | None

    def to_json(self) -> dict:
        return {"speed": _round(self.speed), "along": _round(self.along), "cross": _round(self.cross)}


@dataclass(frozen=True)
class Summary:
    dives: int               # rows where the glider, the forecast and GliADCIRC all have a value
    adcirc: Error
    gliadcirc: Error
    warnings: int

    def to_json(self) -> dict:
        return {"dives_compared": self.dives, "mean_error_mps": {"adcirc": self.adcirc.to_json(),
                                                                 "gliadcirc": self.gliadcirc.to_json()},
                "warnings": self.warnings}


@dataclass(frozen=True)
class FlowComparison:
    glider: str
    labels: dict             # {"adcirc": "ADCIRC" | "engine forecast (...)", "gliadcirc": "GliADCIRC"}
    components: Components
    warning_mps: float
    rows: tuple[Row, ...]    # oldest first, one per surfacing
    forecast: tuple[AheadPoint, ...]
    forecast_from: str       # where the next 12 h are predicted: "along plan N's predicted track", ...
    summary: Summary

    def to_json(self, last: int | None = None) -> dict:
        """The command's JSON; `last`: only the newest rows (the TUI's snapshot)."""
        rows = self.rows if last is None else self.rows[-last:]
        return {
            "glider": self.glider, "labels": dict(self.labels), "warning_mps": self.warning_mps,
            "components": {"along": self.components.first, "cross": self.components.second,
                           "coast_angle_deg": self.components.coast_angle_deg},
            "rows": [r.to_json() for r in rows], "forecast": [p.to_json() for p in self.forecast],
            "forecast_from": self.forecast_from, "summary": self.summary.to_json(),
        }


def _round(x: float | None, digits: int = 4) -> float | None:
    return None if x is None else round(float(x), digits)


# (times s, lats, lons) -> (du, dv) m/s: GliADCIRC's correction is not the same everywhere (its local part)
Correction = Callable[[np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


def compare_flow(fixes: Sequence[Fix], model: FlowField, correction: Correction, *, glider: str,
                 labels: dict, coast_angle_deg: float | None, warning_mps: float,
                 surface_time_s: float = 0.0, longest_dive_s: float | None = None,
                 track: Sequence[tuple[float, float, float]] | None = None, track_from: str = "",
                 ahead_s: float = AHEAD_S, step_s: float = AHEAD_STEP_S,
                 samples: int = DIVE_SAMPLES) -> FlowComparison:
    """The comparison over `fixes` (the glider's track, oldest first).

    `model`: the forecast; `correction`: GliADCIRC's over it (`GliADCIRC.correction_at`,
    already fed the glider's estimates: its value at a time uses only the estimates known
    then), so GliADCIRC is the model plus it, the model read once. `track`:
    (time s, lat, lon) points the glider is predicted to follow after the last fix
    (a plan's predicted track), described by `track_from`; None: at the last fix.
    """
    comp = components(coast_angle_deg)
    fixes = sorted(fixes, key=lambda f: (f.time_s, f.surfacing_id))
    dives: list[Dive] = []
    where: list[int] = []            # the row index of each dive
    no_dive: dict[int, str] = {}
    for i, fix in enumerate(fixes):
        if i == 0:
            no_dive[i] = "the first fix on record: no dive before it"
            continue
        before = fixes[i - 1]
        t0 = before.time_s + surface_time_s
        if not t0 < fix.time_s or (longest_dive_s is not None and fix.time_s - t0 > longest_dive_s):
            hours = (fix.time_s - before.time_s) / 3600.0
            no_dive[i] = f"{hours:.1f} h after the fix before it: surfacings missed, the dive's path is unknown"
            continue
        u, v = fix.glider if fix.glider is not None else (math.nan, math.nan)
        dives.append(Dive(fix.surfacing_id, t0, fix.time_s, (before.lat, before.lon), (fix.lat, fix.lon), u, v))
        where.append(i)

    model_means, corrected_means = _dive_values(model, correction, dives, comp, samples)
    by_row = {i: (a, g) for i, a, g in zip(where, model_means, corrected_means)}
    rows = []
    for i, fix in enumerate(fixes):
        glider_value = None if fix.glider is None else _value(comp, *fix.glider)
        if i in by_row:
            a, g = by_row[i]
        else:
            a = g = _none(NO_DIVE, no_dive[i])
        rows.append(Row(fix.surfacing_id, fix.time_s, fix.lat, fix.lon, glider_value, a, g,
                        _warning(glider_value, g if g.ok else a, warning_mps)))

    ahead: list[AheadPoint] = []
    where_ahead = ""
    if fixes:
        last = fixes[-1]
        times = last.time_s + np.arange(0.0, ahead_s + 1e-6, step_s)
        if track and len(track) >= 2:
            pt = np.array([p[0] for p in track])
            lats = np.interp(times, pt, [p[1] for p in track])
            lons = np.interp(times, pt, [p[2] for p in track])
            where_ahead = track_from
        else:
            lats, lons = np.full(times.shape, last.lat), np.full(times.shape, last.lon)
            where_ahead = "at the last fix"
        a_values, g_values = _point_values(model, correction, lats, lons, times, comp)
        for t, la, lo, a, g in zip(times, lats, lons, a_values, g_values):
            best = g if g.ok else a
            ahead.append(AheadPoint(float(t), float(la), float(lo), a, g,
                                    best.ok and best.speed > warning_mps))
    return FlowComparison(glider, dict(labels), comp, float(warning_mps), tuple(rows), tuple(ahead), where_ahead,
                          _summary(rows))


def _warning(glider: Value | None, prediction: Value, threshold: float) -> bool:
    return bool(glider is not None and prediction.ok and glider.speed > threshold and prediction.speed > threshold)


def _dive_values(model: FlowField, correction: Correction, dives: list[Dive], comp: Components,
                 samples: int) -> tuple[list[Value], list[Value]]:
    """The model's and GliADCIRC's means over each dive, or why there is none.

    GliADCIRC as predicted before the dive: the estimate that ends it is known from its
    fix on, so its correction is taken up to a second before the fix (else the dive's
    last point would see the answer).
    """
    if not dives:
        return [], []
    lat, lon, t = dive_points(dives, samples)
    sample = model.velocity(lat, lon, t)
    du, dv = correction(np.minimum(t, np.array([d.end_s for d in dives])[:, None] - KNOWN_AFTER_S), lat, lon)
    status = np.asarray(sample.status)
    a_out, g_out = [], []
    for k, d in enumerate(dives):
        bad = status[k][status[k] != FlowStatus.OK]
        if bad.size:
            worst = int(np.bincount(bad).argmax())
            a_out.append(_none(status_name(worst), _why(model, worst, int(bad.size), samples, d)))
            g_out.append(a_out[-1])
        else:
            u, v = float(np.mean(sample.u[k])), float(np.mean(sample.v[k]))
            a_out.append(_value(comp, u, v))
            g_out.append(_value(comp, u + float(np.mean(du[k])), v + float(np.mean(dv[k]))))
    return a_out, g_out


def _point_values(model: FlowField, correction: Correction, lats, lons, times,
                  comp: Components) -> tuple[list[Value], list[Value]]:
    sample = model.velocity(lats, lons, times)
    du, dv = correction(times, lats, lons)
    a_out, g_out = [], []
    for k in range(len(times)):
        s = int(sample.status[k])
        if s == FlowStatus.OK:
            a_out.append(_value(comp, float(sample.u[k]), float(sample.v[k])))
            g_out.append(_value(comp, float(sample.u[k] + du[k]), float(sample.v[k] + dv[k])))
        else:
            a_out.append(_none(status_name(s), _why(model, s)))
            g_out.append(a_out[-1])
    return a_out, g_out


def _why(flow: FlowField, status: int, bad: int = 1, samples: int = 1, dive: Dive | None = None) -> str:
    part = f"{bad} of the dive's {samples} points" if dive is not None else "there"
    if status == FlowStatus.OUTSIDE:
        return f"outside the forecast's domain ({part})"
    if status == FlowStatus.NO_DATA:
        return f"the forecast has no value ({part}: a dry node, a masked cell or a hole between records)"
    if status == FlowStatus.OUT_OF_TIME:
        info = forecast_of(flow)
        span = "" if info is None else (f": it is valid {utc_iso(from_epoch_s(info.valid_from_s))} to "
                                        f"{utc_iso(from_epoch_s(info.valid_until_s))}")
        return f"outside the forecast's time span ({part}){span}"
    return status_name(status)


def _summary(rows: list[Row]) -> Summary:
    both = [r for r in rows if r.glider is not None and r.adcirc.ok and r.gliadcirc.ok]

    def error(pick) -> Error:
        if not both:
            return Error(None, None, None)
        d = [(r.glider.u - pick(r).u, r.glider.v - pick(r).v, r.glider.along - pick(r).along,
              r.glider.cross - pick(r).cross) for r in both]
        return Error(float(np.mean([math.hypot(a, b) for a, b, _, _ in d])),
                     float(np.mean([abs(x[2]) for x in d])), float(np.mean([abs(x[3]) for x in d])))

    return Summary(len(both), error(lambda r: r.adcirc), error(lambda r: r.gliadcirc),
                   sum(1 for r in rows if r.warning))
