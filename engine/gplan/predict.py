"""Where the glider will go: the one glider model (`engine.glider`) flown through the forecast flow.

The planner's glider is its `GliderModel`; it flies exactly what gsim's glider flies:
at the surface it drifts with the flow; underwater its goto_list steers it by dead
reckoning (`engine.glider.dive`), and its true motion is the forecast flow plus its
through-water velocity, integrated with RK4 (`engine.glider.integrate`). Where the
forecast has no value the flow counts as zero and the path says how much of it that was.

Two things the planner cannot know, and how it stands in for them:

- The fix dead reckoning starts from is the glider's last GPS fix before it dives,
  taken within a minute of diving (gsim: half a minute). The planner takes its
  predicted dive position and time: the glider's dead reckoning then differs by
  (its current estimate − the surface drift) x that minute, centimetres to metres.
- Depths. When its list completes mid-dive the glider climbs to the surface; the
  planner surfaces it at once (a climb from 30 m at 0.15 m/s takes 200 s).
"""
from __future__ import annotations

import math

import numpy as np

from engine.flow.base import FlowField
from engine.geo import LocalFrame
from engine.glider.dive import DiveFlight, fly_dive
from engine.glider.flow_frame import FlowInFrame
from engine.glider.goto_list import GotoList, WaypointList
from engine.glider.integrate import Path, rk4_path, rk4_path_stepwise, rk4_paths, step_times, still_path
from engine.gplan.model import GliderModel

INTEGRATORS = {"sweeps": rk4_path, "stepwise": rk4_path_stepwise}
# many paths at once: the sweeps share each flow call; stepping has nothing to share
MANY = {"sweeps": rk4_paths, "stepwise": lambda flow, paths: [rk4_path_stepwise(flow, *p) for p in paths]}


class Predictor:
    """The planner's glider in the forecast, in a frame about the fix (x east, y north, metres)."""

    def __init__(self, glider: GliderModel, flow: FlowField | None, frame: LocalFrame, *, dt_s: float,
                 integrator: str = "sweeps"):
        if integrator not in INTEGRATORS:
            raise ValueError(f"integrator must be one of {', '.join(INTEGRATORS)}, not {integrator!r}")
        self.glider = glider
        self.frame = frame
        self.flow = FlowInFrame(flow, frame)
        self.dt_s = dt_s
        self.integrate = INTEGRATORS[integrator]
        self.integrate_many = MANY[integrator]

    def goto(self, points_xy, num_legs_to_run: int, x: float, y: float, t: float, index: int = 0) -> GotoList:
        """The goto_list of these waypoints as the glider loads it at (x, y) at time t, heading for `index`."""
        lats, lons = self.frame.to_latlon(np.array([p[0] for p in points_xy]), np.array([p[1] for p in points_xy]))
        wlist = WaypointList(tuple(zip(lats.tolist(), lons.tolist())), num_legs_to_run=num_legs_to_run,
                             initial_wpt=index, list_when_wpt_dist_m=self.glider.waypoint_radius_m, source="plan")
        return GotoList(wlist, self.frame, x, y, t)

    def drift(self, x: float, y: float, t: float, duration_s: float, known: Path | None = None) -> Path:
        """At the surface: carried by the flow. `known`: a drift already integrated, returned when it starts at
        (x, y, t) and ends at t + duration_s, as this one would (the horizon flown again from the same places)."""
        if duration_s <= 0:
            return still_path(x, y, t)
        if known is not None and (known.x[0], known.y[0], known.t[0], known.t[-1]) == (x, y, t, t + duration_s):
            return known
        times = step_times(t, t + duration_s, (), self.dt_s)
        n = len(times) - 1
        return self.integrate(self.flow, x, y, times, np.zeros(n), np.zeros(n))

    def dive(self, x: float, y: float, t: float, goto: GotoList,
             estimate: tuple[float, float] | None, overrun: tuple[float, float] | None = None,
             known: tuple[DiveFlight, Path] | None = None) -> tuple[DiveFlight, Path]:
        """One dive from (x, y) at t flying `goto`, with the current estimate the glider has then
        (`overrun`: `engine.glider.dive.fly_dive`'s, for a dive flown past its expected time). `known`: a dive
        already flown; its path is reused when this one starts at the same place and steers the same steps
        (the path is a function of those alone: integrating it again gives it to the bit)."""
        flight = self._fly(x, y, t, goto, estimate, overrun)
        if known is not None and _same_steps(x, y, flight, *known):
            return flight, known[1]
        return flight, self.integrate(self.flow, x, y, flight.times, flight.water_u, flight.water_v)

    def dives(self, x: float, y: float, t: float, gotos, estimate) -> list[tuple[DiveFlight, Path]]:
        """`dive` for each of `gotos` (candidates from one place): each the same (flight, path), integrated together."""
        flights = [self._fly(x, y, t, goto, estimate) for goto in gotos]
        paths = self.integrate_many(self.flow, [(x, y, f.times, f.water_u, f.water_v) for f in flights])
        return list(zip(flights, paths))

    def _fly(self, x, y, t, goto, estimate, overrun=None) -> DiveFlight:
        g = self.glider
        return fly_dive(goto, (x, y, t), estimate, correction=g.current_correction, speed_mps=g.speed_mps,
                        t0=t, duration_s=g.surfacing_interval_s, max_dt_s=self.dt_s,
                        heading_bias_rad=math.radians(g.heading_bias_deg),
                        overrun=overrun if overrun is not None and overrun[1] != 1.0 else None)


def _same_steps(x: float, y: float, flight: DiveFlight, known_flight: DiveFlight, known_path: Path) -> bool:
    """Whether a dive from (x, y) flying `flight` is `known_path`: the same start and the same through-water steps."""
    return ((float(known_path.x[0]), float(known_path.y[0])) == (float(x), float(y))
            and np.array_equal(flight.times, known_flight.times) and np.array_equal(flight.water_u, known_flight.water_u)
            and np.array_equal(flight.water_v, known_flight.water_v))
