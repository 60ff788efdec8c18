"""GliADCIRC: a forecast corrected by what the glider measured (docs/navigation.md section 5).

    GliADCIRC(t) = forecast(t) + correction(t)

The forecast keeps the tide's high frequencies; the correction is the slow part of what
it gets wrong: each dive's residual (the glider's m_water_vx/vy less the forecast averaged
over the same dive, engine.flow.dive_mean) averaged over the dives of the last `window`
(one M2 period: it keeps a steady residual and cancels one that turns with the tide).
With six dives or more over `tide_fit_h` the residuals are fitted as a steady part plus an
M2 harmonic, so a forecast tide that is early, late, too strong or too weak is carried too
(`tide_fit_h: null`: the mean only). Ahead of the last estimate the correction decays as
exp(-dt / decay); `correction_at(t)` is only what was known at t, never a hindcast; before
the first estimate the field is the forecast.

A residual that varies in space (a jet, an eddy the forecast lacks) is more than that fit can
hold: a glider crossing a jet every leg averages it over the line, too weak in the jet and a
current that is not there outside it. So beside the fit, which is the same everywhere, the
correction has a local part (`local_km`): what the fit leaves of each dive's residual over the
last `local_window_h` (its anomaly), objectively mapped (a Gaussian process of length
`local_km`, each dive the mean along its line), so it is none far from every dive. It is scaled
by its skill: how much of each dive's anomaly the dives of other passes (more than
LOCAL_APART_S away in time) foretell. A glider's noise, or an error that changes in time, is not
foretold by another pass, and leaves the correction the same everywhere; a jet crossed every
leg is (skill 0.8-0.95 from the second pass). With some skill the fit and the local part are
fitted in turn. `local_km: null`: uniform in space, as before.

The glider's compass error is in its estimates too: its dead reckoning runs on the heading its
compass reads, so what it truly flew beside that shows as a current across its heading, b x
its speed, that reverses when the heading does (at every end of a line). Given the glider's
speed (`learn` passes the model's), each fit also takes one b for u and v, each dive's
residual less b x its dead-reckoned through-water velocity turned 90 deg clockwise
(`_across`), held toward none by COMPASS_PRIOR_DIVES (dives all on one heading cannot tell
it from a steady residual, and leave it there). The correction is then the flow's alone, and
`compass_error_deg` is what the planner's glider flies (engine.run.cycle._with_compass).

A residual is not used when the estimate is missing, exactly 0, 0 (the firmware's value
before its first), faster than `max_estimate_mps`, off the forecast along the dive, or an
outlier (`outlier_mps` plus the forecast's own speed over the dive: a forecast may be wrong
by as much as it says) that the next dive does not confirm; two dives in a row saying the
same new thing restart the filter. Measured: README, "Navigation that survives a wrong
forecast".
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np

from engine.flow.base import FlowField, FlowSample, to_epoch_s
from engine.flow.dive_mean import DIVE_SAMPLES, Dive, dive_means, dives
from engine.flow.forecast import current_field, forecast_of
from engine.flow.tide import M2_PERIOD_S
from engine.geo import LocalFrame, along_across

ZERO_ESTIMATE = (0.0, 0.0)   # the firmware's m_water_vx/vy before it has an estimate
OMEGA_M2 = 2.0 * math.pi / M2_PERIOD_S
MIN_FIT_DIVES = 6            # a steady part and an M2 harmonic in u and v: 3 unknowns each, twice as many dives
# The glider's compass error, fitted beside the flow's (a vehicle's, not the ocean's): its estimates absorb it as a
# current across its heading that turns with the heading. Held toward none by this many dives' worth of prior,
# so dives all on one heading (where it cannot be told from a steady residual) leave it to the residual.
COMPASS_PRIOR_DIVES = 1.0
MAX_COMPASS_DEG = 10.0
# The local part (GliADCIRC._fit_with_local): each dive taken at LOCAL_SAMPLES points along its line; a dive's
# anomaly noisy by LOCAL_NOISE of the signal's variance (0.02 m/s of a 0.05 m/s jet's); its skill judged on the
# dives of other passes, more than LOCAL_APART_S from it.
LOCAL_SAMPLES = 5
LOCAL_NOISE = 0.16
LOCAL_APART_S = 8 * 3600.0
LOCAL_REACH, LOCAL_STEP, LOCAL_MAX_NODES = 4.0, 0.25, 40_000   # the grid it is interpolated on (_Grid)
LOCAL_ITERATIONS = 3      # the fit and the local part fitted in turn (GliADCIRC._fit_with_local)


@dataclass(frozen=True)
class Residual:
    """One dive's glider estimate beside the forecast's mean over it, and whether it was used."""

    surfacing_id: int
    time_s: float                  # the fix that ended the dive
    start_s: float                 # when the dive began
    glider: tuple[float, float]    # the glider's estimate (u, v) m/s
    model: tuple[float, float]     # the forecast's dive mean (NaN: none)
    used: bool
    why: str = ""                  # why not used ("" when used)
    # the glider's dead-reckoned through-water velocity over the dive turned 90 deg clockwise (m/s): a compass
    # error of b radians shows in its estimate as b times this (0, 0: not known, or not believable)
    across: tuple[float, float] = (0.0, 0.0)
    path: tuple[tuple[float, float], tuple[float, float]] | None = None   # the fixes before and after (lat, lon)

    @property
    def residual(self) -> tuple[float, float]:
        return self.glider[0] - self.model[0], self.glider[1] - self.model[1]

    def describe(self) -> dict:
        return {"surfacing_id": self.surfacing_id, "glider": [round(x, 4) for x in self.glider],
                "model": [None if math.isnan(x) else round(x, 4) for x in self.model], "used": self.used,
                **({"why": self.why} if self.why else {})}


class GliADCIRC:
    """A FlowField: `model` plus the glider-learned correction (a function of time, plus a local part near the dives)."""

    def __init__(self, model: FlowField, *, window_h: float = 12.42, decay_h: float = 48.0,
                 outlier_mps: float = 0.25, max_estimate_mps: float = 1.5, tide_fit_h: float | None = 37.26,
                 local_km: float | None = 2.5, local_window_h: float = 72.0):
        self.model = model
        self.window_s = window_h * 3600.0
        self.tide_fit_s = None if tide_fit_h is None else tide_fit_h * 3600.0
        self.decay_s = decay_h * 3600.0
        self.outlier_mps = outlier_mps
        self.max_estimate_mps = max_estimate_mps
        self.local_m = None if local_km is None else local_km * 1000.0
        self.local_window_s = local_window_h * 3600.0
        # the local part after each accepted estimate: its dives' points (frame metres, dives x LOCAL_SAMPLES)
        # and their anomalies times its skill (dives x 2, m/s), in a frame about the first dive's start
        self._local: list[tuple[np.ndarray, np.ndarray, np.ndarray] | None] = []   # None: none
        self._grids: dict[int, _Grid] = {}
        self._skills: list[float] = []     # each state's skill, for the journal's details
        self._states: dict[tuple, tuple] = {}
        self._frame: LocalFrame | None = None   # set by the first dive ever learned: the states are all in it
        self.residuals: list[Residual] = []
        # the filter's state after each accepted estimate: its time (s) and coefficients
        # [steady, M2 cos, M2 sin] x [u, v] (m/s)
        self._times = np.empty(0)
        self._coef = np.empty((0, 3, 2))
        self._compass = np.empty(0)      # the compass error fitted with each, radians clockwise
        self._model_means: dict[tuple, tuple[float, float]] = {}

    # --- what the forecast files say, for the gate and the plan's details ----------------

    @property
    def forecast(self):
        return forecast_of(self.model)

    @property
    def problem(self):
        return getattr(self.model, "problem", None)

    def current(self) -> "GliADCIRC":
        """This field over the model's newest cycle (a watched forecast folder); itself otherwise."""
        now = current_field(self.model)
        if now is self.model:
            return self
        return GliADCIRC(now, window_h=self.window_s / 3600.0, decay_h=self.decay_s / 3600.0,
                         outlier_mps=self.outlier_mps, max_estimate_mps=self.max_estimate_mps,
                         tide_fit_h=None if self.tide_fit_s is None else self.tide_fit_s / 3600.0,
                         local_km=None if self.local_m is None else self.local_m / 1000.0,
                         local_window_h=self.local_window_s / 3600.0)

    # --- learning from the glider --------------------------------------------------------

    def update(self, estimates: Iterable[dict], fixes: Sequence, *, surface_time_s: float = 0.0,
               longest_dive_s: float | None = None, speed_mps: float | None = None) -> "GliADCIRC":
        """Learn from every journaled glider estimate (rebuilt from all of them: the same journal, the same field).

        `estimates`: `Journal.flow_estimates(glider, "glider")`; `fixes`: the glider's
        surfacings oldest first (`Journal.surfacings(glider, rejected=False)`), to
        find each dive's start; `surface_time_s`: the time at the surface before a dive;
        `speed_mps`: the glider's through-water speed, to fit its compass error too
        (None: not fitted).
        """
        found = dives(estimates, fixes, surface_time_s=surface_time_s, longest_dive_s=longest_dive_s)
        means = self._means(found)
        residuals: list[Residual] = []
        accepted: list[Residual] = []
        times, coefs, compass, local = [], [], [], []
        self._skills = []
        pending: Residual | None = None     # an outlier the next dive may confirm as a change
        for d, m in zip(found, means):
            glider = (d.u_mps, d.v_mps)
            why = self._unusable(glider, m)
            if why:
                residuals.append(Residual(d.surfacing_id, d.end_s, d.start_s, glider, m, False, why))
                continue
            r = (glider[0] - m[0], glider[1] - m[1])
            across = _across(d, speed_mps)
            if accepted:
                cu, cv = _regressors(d.start_s, d.end_s) @ coefs[-1]   # the correction so far, over this dive
                cu, cv = cu + compass[-1] * across[0], cv + compass[-1] * across[1]
                limit = self.outlier_mps + math.hypot(*m)                # the forecast wrong by as much as it says
                if math.hypot(r[0] - cu, r[1] - cv) > limit:
                    if pending is not None and math.hypot(r[0] - pending.residual[0],
                                                          r[1] - pending.residual[1]) <= self.outlier_mps:
                        # two dives in a row say the same new thing: the ocean changed; restart from them
                        accepted = [dataclasses.replace(pending, used=True, why="")]
                        residuals[residuals.index(pending)] = accepted[0]
                        pending = None
                    else:
                        pending = Residual(d.surfacing_id, d.end_s, d.start_s, glider, m, False,
                                           f"an outlier: {math.hypot(r[0] - cu, r[1] - cv):.2f} m/s from the "
                                           f"correction so far (limit {limit:.2f})", across, (d.start, d.end))
                        residuals.append(pending)
                        continue
            pending = None
            accepted.append(Residual(d.surfacing_id, d.end_s, d.start_s, glider, m, True, "", across,
                                     (d.start, d.end)))
            residuals.append(accepted[-1])
            times.append(d.end_s)
            coef, b, part = self._fit_with_local(accepted, speed_mps)
            coefs.append(coef)
            compass.append(b)
            local.append(part)
        self.residuals = residuals
        self._times, self._coef = np.array(times), np.array(coefs).reshape(-1, 3, 2)
        self._compass = np.array(compass)
        self._local, self._grids = local, {}
        return self

    def _fit_with_local(self, accepted: list[Residual], speed_mps: float | None):
        """`_fit`, and the local part beside it: (coefficients, compass error, local part or None).

        The local part is scaled by its skill (`_local_skill`: how well the dives of other passes foretell
        each dive's anomaly), none where they do not (a glider's noise, an error that changes in time).
        With some skill the two are fitted in turn (LOCAL_ITERATIONS times): the fit to the residuals less
        the local part at each dive, the local part to what that fit leaves. Fitted once, the fit holds the
        mean of a jet over where the glider happened to be, too strong where the jet is not."""
        if self.local_m is None:
            return (*self._fit(accepted, speed_mps), None)
        # the engine learns from every estimate before each plan: each state is worked out once
        key = (speed_mps, tuple((r.surfacing_id, r.glider, r.model, r.across, r.path) for r in accepted))
        if key not in self._states:
            self._states[key] = self._fitted_with_local(accepted, speed_mps)
        coef, b, part, skill = self._states[key]
        self._skills.append(skill)
        return coef, b, part

    def _fitted_with_local(self, accepted: list[Residual], speed_mps: float | None):
        coef, b = self._fit(accepted, speed_mps)
        xs, ys, anomaly, recent = self._anomalies(accepted, coef, b)
        skill = self._skill(xs, ys, anomaly, recent)
        for _ in range(LOCAL_ITERATIONS if skill > 0 else 0):
            here = _local_map(xs, ys, skill * anomaly, xs.reshape(-1), ys.reshape(-1), self.local_m)
            here = here.reshape(len(recent), LOCAL_SAMPLES, 2).mean(axis=1)    # each dive's mean along its line
            less = {id(r): (r.glider[0] - du, r.glider[1] - dv) for r, (du, dv) in zip(recent, here)}
            coef, b = self._fit([dataclasses.replace(r, glider=less[id(r)]) if id(r) in less else r
                                 for r in accepted], speed_mps)
            xs, ys, anomaly, recent = self._anomalies(accepted, coef, b)
            skill = self._skill(xs, ys, anomaly, recent)
        return coef, b, (xs, ys, skill * anomaly) if skill > 0 else None, skill

    def _skill(self, xs, ys, anomaly, recent) -> float:
        return _local_skill(xs, ys, anomaly, np.array([r.time_s for r in recent]), self.local_m)

    def _anomalies(self, accepted: list[Residual], coef: np.ndarray, b: float):
        """What the fit (`coef`, compass error `b`) leaves of each residual of the last `local_window_h`: the
        dives' points along their lines (frame metres, dives x LOCAL_SAMPLES), those anomalies (dives x 2)
        and the dives."""
        now = accepted[-1].time_s
        recent = [r for r in accepted if now - r.time_s < self.local_window_s - 1.0 and r.path is not None]
        if self._frame is None:
            self._frame = LocalFrame(*recent[-1].path[0])
        fit = np.array([_regressors(r.start_s, r.time_s) for r in recent]) @ coef
        anomaly = np.array([r.residual for r in recent]) - fit - b * np.array([r.across for r in recent])
        f = np.linspace(0.0, 1.0, LOCAL_SAMPLES)
        (x0, y0), (x1, y1) = (self._frame.to_xy(np.array([r.path[i][0] for r in recent]),
                                                np.array([r.path[i][1] for r in recent])) for i in (0, 1))
        xs = x0[:, None] + f * (x1 - x0)[:, None]
        ys = y0[:, None] + f * (y1 - y0)[:, None]
        return xs, ys, anomaly, recent

    def _fit(self, accepted: list[Residual], speed_mps: float | None = None) -> tuple[np.ndarray, float]:
        """The correction's coefficients after the newest dive, [steady, M2 cos, M2 sin] x [u, v], and the
        glider's compass error (radians clockwise; 0 without `speed_mps`).

        The steady part is the mean over the window; with `tide_fit_h` and at least
        MIN_FIT_DIVES dives spanning a whole M2 period within it, the residuals are
        fitted by least squares as a steady part plus an M2 harmonic, each dive by its
        own mean of cos and sin over its hours (like with like). With the glider's speed,
        the compass error is fitted with them, one for u and v (`_with_compass`).
        """
        now = accepted[-1].time_s
        if self.tide_fit_s is not None:
            recent = [r for r in accepted if now - r.time_s < self.tide_fit_s - 1.0]
            if len(recent) >= MIN_FIT_DIVES and now - recent[0].start_s >= M2_PERIOD_S:
                x = np.array([_regressors(r.start_s, r.time_s) for r in recent])
                return _with_compass(x, recent, speed_mps)
        recent = [r for r in accepted if now - r.time_s < self.window_s - 1.0]   # the newest is always in
        coef, b = _with_compass(np.ones((len(recent), 1)), recent, speed_mps)
        out = np.zeros((3, 2))
        out[0] = coef[0]
        return out, b

    def learn(self, journal, glider: str, vehicle) -> "GliADCIRC":
        """`update` from what the journal holds of `glider` (its estimates and fixes); `vehicle`: the engine's
        GliderModel (the time at the surface before each dive; a dive longer than two intervals is not one)."""
        return self.update(journal.flow_estimates(glider, "glider"), journal.surfacings(glider, rejected=False),
                           surface_time_s=vehicle.surface_time_s,
                           longest_dive_s=vehicle.longest_dive_s, speed_mps=vehicle.speed_mps)

    @property
    def compass_error_deg(self) -> float:
        """The glider's compass error as last fitted: it flies this far clockwise of the heading it believes."""
        return float(math.degrees(self._compass[-1])) if self._compass.size else 0.0

    def _unusable(self, glider: tuple[float, float], model: tuple[float, float]) -> str:
        if glider == ZERO_ESTIMATE:
            return "0, 0: the firmware's value before its first estimate"
        speed = math.hypot(*glider)
        if not speed <= self.max_estimate_mps:
            return f"the glider's estimate {speed:.2f} m/s is faster than {self.max_estimate_mps:g} m/s"
        if not (math.isfinite(model[0]) and math.isfinite(model[1])):
            return "the forecast has no value along the dive"
        return ""

    def _means(self, found: list[Dive]) -> list[tuple[float, float]]:
        keys = [(d.surfacing_id, d.start_s, d.end_s, d.start, d.end) for d in found]
        todo = [d for d, k in zip(found, keys) if k not in self._model_means]
        for d, m in zip(todo, dive_means(self.model, todo)):
            self._model_means[(d.surfacing_id, d.start_s, d.end_s, d.start, d.end)] = m
        return [self._model_means[k] for k in keys]

    # --- the corrected field -------------------------------------------------------------

    def correction_at(self, t_s, lat=None, lon=None) -> tuple:
        """(du, dv) m/s added to the forecast at time(s) t: floats for a scalar t, arrays otherwise.

        With `lat`, `lon` (broadcast with t) the local part there too; without, the fit's alone (the
        same everywhere)."""
        t = np.asarray(to_epoch_s(t_s), dtype=float)
        if lat is not None:
            lat, lon, t = np.broadcast_arrays(np.asarray(lat, dtype=float), np.asarray(lon, dtype=float), t)
        if not self._times.size:
            zero = np.zeros(t.shape)
            return (0.0, 0.0) if t.ndim == 0 else (zero, zero.copy())
        k = np.searchsorted(self._times, t, side="right") - 1
        known = k >= 0
        kk = np.clip(k, 0, None)
        fade = np.where(known, np.exp(-np.maximum(t - self._times[kk], 0.0) / self.decay_s), 0.0)
        c = self._coef[kk]                               # (..., 3, 2)
        phase = OMEGA_M2 * t
        cos, sin = np.cos(phase), np.sin(phase)
        du = c[..., 0, 0] + c[..., 1, 0] * cos + c[..., 2, 0] * sin
        dv = c[..., 0, 1] + c[..., 1, 1] * cos + c[..., 2, 1] * sin
        if lat is not None and any(part is not None for part in self._local):
            lu, lv = self._local_at(kk, lat, lon)
            du, dv = du + lu, dv + lv
        du, dv = du * fade, dv * fade
        return (float(du), float(dv)) if t.ndim == 0 else (du, dv)

    def _local_at(self, kk: np.ndarray, lat: np.ndarray, lon: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The local part at each point, as known after estimate kk there (arrays of one shape)."""
        x, y = self._frame.to_xy(lat, lon)
        du, dv = np.zeros(kk.shape), np.zeros(kk.shape)
        for k in np.unique(kk):
            if self._local[k] is None:
                continue        # no skill: none
            at = kk == k
            du[at], dv[at] = self._local_grid(int(k)).at(x[at], y[at])
        return du, dv

    def _local_grid(self, k: int) -> "_Grid":
        """The local part after estimate k on a grid over its dives (a planner samples it tens of thousands of
        times a plan: worked out once per estimate, then interpolated)."""
        grid = self._grids.get(k)
        if grid is None:
            grid = self._grids[k] = _Grid.of(*self._local[k], self.local_m)
        return grid

    def velocity(self, lat, lon, t) -> FlowSample:
        s = self.model.velocity(lat, lon, t)
        if not self._times.size:
            return s
        shape = np.shape(s.u)
        du, dv = self.correction_at(np.broadcast_to(to_epoch_s(t), shape), np.broadcast_to(lat, shape),
                                    np.broadcast_to(lon, shape))
        return FlowSample(s.u + du, s.v + dv, s.status, s.forecast)   # NaN stays NaN where the model has none

    def describe(self, t_s: float | None = None) -> dict:
        """The correction for the journal (each plan's details) and `genios engine status`."""
        used = [r for r in self.residuals if r.used]
        out: dict = {"type": "gliadcirc", "dives_used": len(used),
                     "dives_not_used": [r.describe() for r in self.residuals if not r.used][-5:],
                     "window_h": round(self.window_s / 3600.0, 3),
                     "decay_h": round(self.decay_s / 3600.0, 3)}
        if t_s is not None:
            du, dv = self.correction_at(t_s)
            out["correction_mps"] = [round(du, 4), round(dv, 4)]
        if used:
            out["last_residual_mps"] = [round(x, 4) for x in used[-1].residual]
        if self._times.size and self.tide_fit_s is not None:
            c = self._coef[-1]
            out["tide_fit_h"] = round(self.tide_fit_s / 3600.0, 3)
            out["m2_amplitude_mps"] = [round(float(math.hypot(c[1, i], c[2, i])), 4) for i in (0, 1)]
        if self._compass.size:
            out["compass_error_deg"] = round(self.compass_error_deg, 2)
        if self._skills:
            out["local_skill"] = round(self._skills[-1], 2)   # how much of the local part is used (0: none)
        return out


@dataclass(frozen=True)
class _Grid:
    """The local part on a regular grid (frame metres), bilinear between nodes, none beyond it.

    Each node: the objective map of the dives' anomalies (`_local_map`). The grid reaches LOCAL_REACH
    scales beyond the dives (a Gaussian there is below 1e-3); its step is LOCAL_STEP of the scale (the
    interpolation within 1 % of the peak), coarser only to stay within LOCAL_MAX_NODES.
    """

    x0: float
    y0: float
    step: float
    u: np.ndarray     # (ny, nx) m/s
    v: np.ndarray

    @classmethod
    def of(cls, xs: np.ndarray, ys: np.ndarray, anomaly: np.ndarray, scale_m: float) -> "_Grid":
        reach = LOCAL_REACH * scale_m
        x0, y0 = float(xs.min()) - reach, float(ys.min()) - reach
        width, height = float(xs.max()) + reach - x0, float(ys.max()) + reach - y0
        step = max(LOCAL_STEP * scale_m, math.sqrt(width * height / LOCAL_MAX_NODES))
        gx = x0 + step * np.arange(int(math.ceil(width / step)) + 1)
        gy = y0 + step * np.arange(int(math.ceil(height / step)) + 1)
        px, py = np.meshgrid(gx, gy)
        part = _local_map(xs, ys, anomaly, px.reshape(-1), py.reshape(-1), scale_m)
        return cls(x0, y0, step, part[:, 0].reshape(px.shape), part[:, 1].reshape(px.shape))

    def at(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        ny, nx = self.u.shape
        fx, fy = (x - self.x0) / self.step, (y - self.y0) / self.step
        inside = (fx >= 0) & (fx <= nx - 1) & (fy >= 0) & (fy <= ny - 1)
        ix = np.clip(np.floor(fx).astype(int), 0, nx - 2)
        iy = np.clip(np.floor(fy).astype(int), 0, ny - 2)
        tx, ty = np.clip(fx - ix, 0.0, 1.0), np.clip(fy - iy, 0.0, 1.0)

        def lerp(g):
            low = g[iy, ix] * (1 - tx) + g[iy, ix + 1] * tx
            high = g[iy + 1, ix] * (1 - tx) + g[iy + 1, ix + 1] * tx
            return np.where(inside, low * (1 - ty) + high * ty, 0.0)

        return lerp(self.u), lerp(self.v)


def _local_map(xs: np.ndarray, ys: np.ndarray, anomaly: np.ndarray, px: np.ndarray, py: np.ndarray,
               scale_m: float) -> np.ndarray:
    """The local part at points (px, py) (points x 2, m/s) from the dives' anomalies (xs, ys: their points,
    dives x LOCAL_SAMPLES): an objective map (a Gaussian process of length `scale_m`, each dive the mean along
    its line, its anomaly noisy by LOCAL_NOISE of the signal's variance), none far from every dive."""
    weights = _local_weights(xs, ys, anomaly, scale_m)
    return _kernel(px[:, None, None], py[:, None, None], xs, ys, scale_m).mean(axis=-1) @ weights


def _local_weights(xs, ys, anomaly, scale_m):
    """The objective map's weights: (K + noise)^-1 anomaly, K the dives' Gaussians averaged along both lines."""
    n = len(xs)
    k = _kernel(xs.reshape(n, 1, -1, 1), ys.reshape(n, 1, -1, 1), xs.reshape(1, n, 1, -1),
                ys.reshape(1, n, 1, -1), scale_m).mean(axis=(2, 3))
    return np.linalg.solve(k + LOCAL_NOISE * np.eye(n), anomaly)


def _local_skill(xs, ys, anomaly, times, scale_m) -> float:
    """How much of the dives' anomalies the map of the other visits foretells (0: none, 1: all): each dive's
    anomaly predicted from the dives more than LOCAL_APART_S from it (another pass, not the dives just
    before and after, whose errors are alike in time as much as in space)."""
    err = total = 0.0
    for i in range(len(xs)):
        others = np.abs(times - times[i]) > LOCAL_APART_S
        total += float(np.sum(anomaly[i] ** 2))
        if not others.any():
            err += float(np.sum(anomaly[i] ** 2))
            continue
        guess = _local_map(xs[others], ys[others], anomaly[others], xs[i], ys[i], scale_m).mean(axis=0)
        err += float(np.sum((anomaly[i] - guess) ** 2))
    return 0.0 if total <= 0 else float(np.clip(1.0 - err / total, 0.0, 1.0))


def _kernel(x1, y1, x2, y2, scale_m):
    return np.exp(-0.5 * ((x1 - x2) ** 2 + (y1 - y2) ** 2) / scale_m ** 2)


def dive_errors(field: GliADCIRC, along_deg: float | None = None) -> dict | None:
    """How far the forecast and GliADCIRC were from the glider's estimate, dive by dive (like with like).

    For every dive whose estimate was used: the forecast's error (estimate - the model's
    mean over the dive) and GliADCIRC's (the same, less the correction known when the
    dive began: a forecast, not a hindcast), as RMS in m/s, split along and across
    `along_deg` (the coast angle; None: east and north). None before the first dive.
    """
    used = [r for r in field.residuals if r.used]
    if not used:
        return None
    model = np.array([r.residual for r in used])
    # the correction's mean over each dive, as known when it began (its own estimate comes at its end)
    f = np.linspace(0.0, 1.0, DIVE_SAMPLES, endpoint=False)
    lat, lon = (np.array([r.path[0][i] + f * (r.path[1][i] - r.path[0][i]) for r in used]) for i in (0, 1))
    du, dv = field.correction_at(np.array([r.start_s + f * (r.time_s - r.start_s) for r in used]), lat, lon)
    corrected = model - np.column_stack([du.mean(axis=1), dv.mean(axis=1)])

    def rms(e):
        a, b = (e[:, 1], e[:, 0]) if along_deg is None else along_across(e[:, 0], e[:, 1], along_deg)
        return [round(float(np.sqrt(np.mean(a ** 2))), 4), round(float(np.sqrt(np.mean(b ** 2))), 4)]

    m, g = rms(model), rms(corrected)
    return {"dives": len(used), "components": ["north", "east"] if along_deg is None else
            [f"along {along_deg:g}", f"across {(along_deg + 90) % 360:g}"],
            "forecast_rms_mps": m, "gliadcirc_rms_mps": g,
            "lower_pct": [round(100 * (1 - b / a), 1) if a > 0 else None for a, b in zip(m, g)]}


def _across(d: Dive, speed_mps: float | None) -> tuple[float, float]:
    """The dive's dead-reckoned through-water velocity turned 90 deg clockwise (m/s), from its fixes and estimate.

    The glider believes it moved (fix to fix) - its estimate x the time: that is the
    heading it steered, which a compass error b turns into a current of b x this in its
    estimate. (0, 0) without a speed, or when that motion is faster than 1.5 x the speed
    (fixes or an estimate that do not belong together).
    """
    if speed_mps is None or not d.duration_s > 0:
        return 0.0, 0.0
    x, y = LocalFrame(*d.start).to_xy(*d.end)
    wx, wy = float(x) / d.duration_s - d.u_mps, float(y) / d.duration_s - d.v_mps
    if math.hypot(wx, wy) > 1.5 * speed_mps:
        return 0.0, 0.0
    return wy, -wx


def _with_compass(x: np.ndarray, recent: list[Residual], speed_mps: float | None) -> tuple[np.ndarray, float]:
    """Least squares of the residuals on regressors `x` (dives x k) for u and v, and one compass error b shared
    by both (each dive's residual less b x its `across`), held toward 0 by COMPASS_PRIOR_DIVES and within
    MAX_COMPASS_DEG; b is 0 without a speed."""
    y = np.array([r.residual for r in recent])
    if speed_mps is None:
        return np.linalg.lstsq(x, y, rcond=None)[0], 0.0
    n, k = x.shape
    across = np.array([r.across for r in recent])
    a = np.zeros((2 * n + 1, 2 * k + 1))
    a[:n, :k], a[n:2 * n, k:2 * k] = x, x
    a[:n, -1], a[n:2 * n, -1] = across[:, 0], across[:, 1]
    a[-1, -1] = math.sqrt(COMPASS_PRIOR_DIVES) * speed_mps
    sol = np.linalg.lstsq(a, np.concatenate([y[:, 0], y[:, 1], [0.0]]), rcond=None)[0]
    b = float(np.clip(sol[-1], -math.radians(MAX_COMPASS_DEG), math.radians(MAX_COMPASS_DEG)))
    coef = np.linalg.lstsq(x, y - b * across, rcond=None)[0]
    return coef, b


def _regressors(start_s: float, end_s: float) -> np.ndarray:
    """[1, mean cos, mean sin] of the M2 phase over a dive: a dive measures the mean of a harmonic, not its value."""
    a, b = OMEGA_M2 * start_s, OMEGA_M2 * end_s
    span = b - a
    return np.array([1.0, (math.sin(b) - math.sin(a)) / span, (math.cos(a) - math.cos(b)) / span])
