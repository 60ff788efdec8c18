"""How a simulated Slocum moves in depth: saw-tooth yos.

Depth is analytic (a triangle wave at the vertical speed); it only sets how long
a dive lasts, how long the climb after a completed list takes, and how many
inflections it counts. The horizontal motion is the one glider model's
(`engine.glider.dive` steers, `engine.glider.integrate` moves it through the flow).

Simplifications, said plainly: the through-water speed is w / tan(pitch + angle
of attack) at every depth, including the moment of inflection and the climb to
the surface; no pitch or buoyancy dynamics, no stalls, no bottom.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class DiveProfile:
    """The yo the glider flies: depths in metres, vertical speed in m/s, angles in degrees."""

    vertical_speed_mps: float
    pitch_deg: float
    angle_of_attack_deg: float
    min_depth_m: float
    max_depth_m: float

    @property
    def horizontal_speed_mps(self) -> float:
        """Through-water speed: the glide path is pitch + angle of attack below horizontal."""
        return self.vertical_speed_mps / math.tan(math.radians(self.pitch_deg + self.angle_of_attack_deg))

    @property
    def first_descent_s(self) -> float:
        return self.max_depth_m / self.vertical_speed_mps

    @property
    def yo_period_s(self) -> float:
        """One dive and one climb between min and max depth."""
        return 2.0 * (self.max_depth_m - self.min_depth_m) / self.vertical_speed_mps

    def depth_at(self, t_s: float, climb_from_s: float = math.inf) -> float:
        """Depth `t_s` seconds after leaving the surface; the final climb starts at `climb_from_s`."""
        if t_s <= 0.0:
            return 0.0
        if t_s > climb_from_s:
            return max(0.0, self.depth_at(climb_from_s) - self.vertical_speed_mps * (t_s - climb_from_s))
        w = self.vertical_speed_mps
        if t_s <= self.first_descent_s:
            return w * t_s
        span = self.max_depth_m - self.min_depth_m
        if span <= 0.0:
            return self.max_depth_m
        phase = (t_s - self.first_descent_s) % self.yo_period_s
        half = self.yo_period_s / 2.0
        # climbing from max to min, then diving back to max
        return self.max_depth_m - w * phase if phase <= half else self.min_depth_m + w * (phase - half)

    def underwater_s(self, climb_from_s: float) -> float:
        """Leaving the surface to reaching it again when the final climb starts at `climb_from_s`."""
        return climb_from_s + self.depth_at(climb_from_s) / self.vertical_speed_mps

    def climb_start_after_yos(self, yos: int) -> float:
        """The Nth bottom inflection: a yo here is one dive to max depth and one climb."""
        return self.first_descent_s + (yos - 1) * self.yo_period_s

    def inflections(self, t_s: float, climb_from_s: float = math.inf) -> int:
        """Turns in depth (bottom and top of each yo) up to `t_s` after leaving the surface."""
        t = min(t_s, climb_from_s)
        if t <= self.first_descent_s:
            count = 0
        else:
            count = 1 + int((t - self.first_descent_s) // (self.yo_period_s / 2.0))
        # a climb started while diving is one more turn
        if t_s > climb_from_s and self._diving_at(climb_from_s):
            count += 1
        return count

    def _diving_at(self, t_s: float) -> bool:
        if t_s < self.first_descent_s:
            return True
        phase = (t_s - self.first_descent_s) % self.yo_period_s
        return phase > self.yo_period_s / 2.0
