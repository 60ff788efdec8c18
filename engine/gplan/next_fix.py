"""Where the glider will surface next, flying the list it really flies: the prediction every miss is measured by.

At a surfacing the engine knows the fix, the goto list the glider will dive on (the one it
echoed loading, GENIoS's plan it took, the list it was already flying, or only its active
waypoint: `engine.run.flying`), the vehicle as learned from its fixes (`engine.glider.vehicle`)
and the forecast. The one glider model (`Predictor`) flies that: a drift at the surface for
the time it stays up, then the dive, dead reckoned as the firmware does. The dive is flown
`OVERRUN` times longer than expected, so the prediction can be read at whatever time the
next fix comes (`NextFix.at`), never extrapolated: a dive that runs long is still where the
model says it went.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.flow.base import FlowField
from engine.geo import LocalFrame
from engine.glider.goto_list import GotoList, WaypointList
from engine.gplan.model import GliderModel
from engine.gplan.predict import Predictor

OVERRUN = 1.6        # the dive is flown this much longer than the model's interval (a dive longer: a missed call)
STEP_S = 60.0


@dataclass(frozen=True)
class NextFix:
    """The predicted path from the fix (surface drift, then underwater), and the expected surfacing on it."""

    times_s: tuple[float, ...]
    lats: tuple[float, ...]
    lons: tuple[float, ...]
    surfacing: tuple[float, float, float]   # (time s, lat, lon): where the model surfaces it
    water_x: tuple[float, ...] = ()         # the through-water distance flown since the fix, metres east
    water_y: tuple[float, ...] = ()         # ... and north (the flow's part is the rest)

    def at(self, t_s: float) -> tuple[float, float]:
        """Where the glider is at `t_s` on the predicted path (its ends held beyond them)."""
        return (float(np.interp(t_s, self.times_s, self.lats)), float(np.interp(t_s, self.times_s, self.lons)))

    def water_at(self, t_s: float) -> tuple[float, float]:
        """The through-water displacement the model has it fly from the fix to `t_s` (east, north metres)."""
        return (float(np.interp(t_s, self.times_s, self.water_x)), float(np.interp(t_s, self.times_s, self.water_y)))

    def to_json(self, every: int = 10) -> dict:
        """A lean copy for the journal: every `every`-th point and the last."""
        keep = sorted(set(range(0, len(self.times_s), every)) | {len(self.times_s) - 1})
        return {"track": [[round(self.times_s[i], 1), round(self.lats[i], 7), round(self.lons[i], 7),
                           round(self.water_x[i], 1), round(self.water_y[i], 1)] for i in keep],
                "surfacing": [round(self.surfacing[0], 1), round(self.surfacing[1], 7), round(self.surfacing[2], 7)]}

    @classmethod
    def from_json(cls, data: dict) -> "NextFix":
        t, lat, lon, wx, wy = zip(*data["track"])
        return cls(tuple(t), tuple(lat), tuple(lon), tuple(data["surfacing"]), tuple(wx), tuple(wy))


def predict_next_fix(fix: tuple[float, float], fix_time_s: float, flying: WaypointList, glider: GliderModel,
                     flow: FlowField | None, estimate: tuple[float, float] | None) -> NextFix:
    """The glider from its fix at `fix_time_s`, flying `flying` (its `initial_wpt` the waypoint it heads for)."""
    frame = LocalFrame(*fix)
    predict = Predictor(glider, flow, frame, dt_s=STEP_S)
    drift = predict.drift(0.0, 0.0, fix_time_s, glider.surface_time_s)
    x, y = drift.end
    t = fix_time_s + glider.surface_time_s
    goto = GotoList(flying, frame, x, y, t)
    long_dive = GliderModel(**{**glider.__dict__, "surfacing_interval_s": glider.surfacing_interval_s * OVERRUN})
    # past its expected time the glider flies on at the fraction of its speed it was learned to
    flight, path = Predictor(long_dive, flow, frame, dt_s=STEP_S).dive(
        x, y, t, goto, estimate, overrun=(glider.surfacing_interval_s, glider.overrun_speed_fraction))
    times = np.concatenate([drift.t, path.t[1:]])
    xs, ys = np.concatenate([drift.x, path.x[1:]]), np.concatenate([drift.y, path.y[1:]])
    steps = np.diff(flight.times)
    wx = np.concatenate([np.zeros(len(drift.t)), np.cumsum(flight.water_u * steps)])
    wy = np.concatenate([np.zeros(len(drift.t)), np.cumsum(flight.water_v * steps)])
    lats, lons = frame.to_latlon(xs, ys)
    end_s = t + glider.surfacing_interval_s
    surf_lat, surf_lon = float(np.interp(end_s, times, lats)), float(np.interp(end_s, times, lons))
    return NextFix(tuple(times.tolist()), tuple(np.asarray(lats).tolist()), tuple(np.asarray(lons).tolist()),
                   (end_s, surf_lat, surf_lon), tuple(wx.tolist()), tuple(wy.tolist()))
