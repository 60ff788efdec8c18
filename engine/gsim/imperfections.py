"""How the simulated glider differs from the engine's model of it, dive by dive.

The engine's model of a glider (`engine.glider`, `engine.gplan`) flies at one speed,
on the heading it commands, for one dive length, and calls in at every surfacing.
Left at that, gsim's glider is the model's twin, and a mission flown on gsim only
shows that the code agrees with itself. A real Slocum (sunfish, Labrador Sea 2022:
through-water speed p10-p90 0.19-0.27 m/s about a median of 0.24, a surfacing every
10.5 h +- 6.5 %, now and then a call that did not come) differs in the ways drawn
here, each from a seeded stream of its own, so the same seed gives the same run
and turning one knob does not move another's draws:

  speed       the dive's through-water speed about the configured one (normal,
              1 sigma `speed_spread_mps`, clipped at 3 sigma). The glider measures
              its own (from its depth rate and pitch), so its dead reckoning and
              m_avg_speed use it; only the engine's model does not know it.
  compass     the heading it truly flies minus the heading its compass reads:
              `compass_bias_deg` (the vehicle's) plus a per-dive normal jitter of
              1 sigma `compass_spread_deg`. Dead reckoning uses the compass, so
              the firmware's current estimate absorbs the error, as on a real
              glider.
  dive length the dive lasts (1 + `underwater_time_spread` z) of its configured
              length (z normal, clipped at 3): with `every_yos` the yo count is
              drawn and rounded (at least 1), so the time follows the yos.
  call        with probability `missed_surfacing_probability` a surfacing's
              Iridium call fails: no log, no pickup; the glider dives again and
              calls at the next surfacing.

All zero (the default) draws nothing and changes nothing: the exact twin.
"""
from __future__ import annotations

import random
from dataclasses import dataclass

from engine.settings.bounds import CLIP_SIGMA


@dataclass(frozen=True)
class Imperfections:
    """The configured imperfections of one simulated glider (all zero: the model's twin)."""

    speed_spread_mps: float = 0.0
    compass_bias_deg: float = 0.0
    compass_spread_deg: float = 0.0
    underwater_time_spread: float = 0.0
    missed_surfacing_probability: float = 0.0

    @property
    def off(self) -> bool:
        return self == Imperfections()


@dataclass(frozen=True)
class DiveDraw:
    """What one dive really is."""

    speed_mps: float            # through-water speed, flown and measured by the glider
    compass_error_deg: float    # true heading minus compass heading (clockwise positive)
    length_factor: float        # the dive's length over the configured one (every_min)
    yos: int | None             # yos before the final climb (every_yos), else None


class Draws:
    """The seeded per-dive and per-surfacing draws of one glider."""

    def __init__(self, imperfections: Imperfections, seed: int, glider: str):
        self.imp = imperfections
        # one stream per kind: a knob turned on or off leaves the others' draws as they were
        self._speed = random.Random(f"gsim-imperfect:{seed}:{glider}:speed")
        self._compass = random.Random(f"gsim-imperfect:{seed}:{glider}:compass")
        self._length = random.Random(f"gsim-imperfect:{seed}:{glider}:length")
        self._call = random.Random(f"gsim-imperfect:{seed}:{glider}:call")

    def dive(self, speed_mps: float, every_yos: int | None) -> DiveDraw:
        imp = self.imp
        speed = speed_mps
        if imp.speed_spread_mps > 0:
            speed = speed_mps + imp.speed_spread_mps * _z(self._speed)
        error = imp.compass_bias_deg
        if imp.compass_spread_deg > 0:
            error = error + imp.compass_spread_deg * _z(self._compass)
        factor, yos = 1.0, every_yos
        if imp.underwater_time_spread > 0:
            factor = 1.0 + imp.underwater_time_spread * _z(self._length)
            if every_yos is not None:
                yos = max(1, round(every_yos * factor))
                factor = yos / every_yos
        return DiveDraw(speed, error, factor, yos)

    def call_fails(self) -> bool:
        p = self.imp.missed_surfacing_probability
        return p > 0 and self._call.random() < p


def _z(rng: random.Random) -> float:
    """A standard normal draw, clipped so that no dive is absurd."""
    return max(-CLIP_SIGMA, min(CLIP_SIGMA, rng.gauss(0.0, 1.0)))
