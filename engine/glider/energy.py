"""The glider's power draw: what a route costs in joules (the route planner's `objective: energy`).

A Slocum's power is a hotel load (computer, sensors, attitude control: on all the time)
plus the buoyancy pump's propulsion. In steady gliding the buoyancy work per second
balances drag, and drag grows with the square of speed, so propulsion power grows with
the speed cubed:

    P(v) = hotel_w + propulsion_ref_w · (v / ref_speed_mps)³      (diving, through-water speed v)
    P    = surface_w                                            (at the surface, drifting)

Defaults, and where they come from (assumed, not measured on a GENIoS glider; only
abstracts and excerpts of the sources were read):

- hotel 1.0 W and propulsion 3.0 W at 0.35 m/s: the orders of magnitude usually quoted
  for a Slocum (about 1 W of electronics and sensors; a few W of buoyancy-pump work at
  its cruising speed, docs/slocum.md section 4). The propulsion-speed-cubed budget
  is the one Bruvik et al. (2020, Ocean Science 16, 291, "A revised ocean glider concept
  to realize Stommel's vision") use to argue that gliders flown at half the speed meet
  long missions' energy needs;
- at the engine's default 0.3 m/s this gives 1.9 W of propulsion, 65 % of the 2.9 W
  total: within the 60-85 % of an electric glider's energy said to go into propulsion
  (the "Autonomous Underwater Gliders" chapter of "Underwater Vehicles", InTech 2009);
- at the surface the hotel load only (the Iridium call's extra draw is not modelled; it is
  the same for every route with the same number of surfacings).

Averaged over a surfacing cycle (dive `surfacing_interval_s`, then `surface_time_s`
drifting) the glider draws `mean_w(v, glider)`; a route's energy is that times its
duration. With one fixed speed the energy is therefore proportional to time, and only a
choice of speeds (`astar.speeds_mps`) makes an energy objective differ from a time one.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SlocumPower:
    hotel_w: float = 1.0             # electronics and sensors, always on (W)
    propulsion_ref_w: float = 3.0    # buoyancy-pump propulsion at ref_speed_mps (W)
    ref_speed_mps: float = 0.35
    surface_w: float = 1.0           # drifting at the surface (W): the hotel load

    def __post_init__(self):
        for name in ("hotel_w", "propulsion_ref_w", "ref_speed_mps", "surface_w"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0) or (name == "ref_speed_mps" and value == 0):
                raise ValueError(f"glider power {name} must be a non-negative number, got {value!r}")

    def dive_w(self, speed_mps):
        """Power while diving at through-water speed `speed_mps` (W)."""
        v = np.asarray(speed_mps, dtype=float)
        return self.hotel_w + self.propulsion_ref_w * (v / self.ref_speed_mps) ** 3

    def mean_w(self, speed_mps, glider):
        """Power averaged over a surfacing cycle (dive at `speed_mps`, then drift at the surface) (W)."""
        dive, surface = glider.surfacing_interval_s, glider.surface_time_s
        return (self.dive_w(speed_mps) * dive + self.surface_w * surface) / (dive + surface)


SLOCUM = SlocumPower()
