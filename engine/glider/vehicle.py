"""The vehicle, learned from its own fixes: through-water speed, time at the surface and between fixes.

A configured speed is a guess (0.3 m/s by default); a real Slocum's varies with its
ballast, its yo depths, biofouling and its battery. What a glider reports says how fast it
really went: over each dive between two trusted fixes its firmware estimates the
depth-averaged current as what its dead reckoning cannot explain, so the through-water
motion is what the current cannot explain:

    water = (fix2 - fix1) - drift - c * underwater     c: the estimate reported at fix2

and its speed is |water| / underwater, where `underwater` is the time between the fixes less
the time it stayed up after the first (its last dialog there, plus the minute before it
dives), and `drift` where the flow carried it at the surface before diving, as the engine's
prediction of the dive had it (the forecast's flow there and then: a dive's mean is no
measure of a tide at the surface; none known, none). Left in the glider's motion, a steady
current's drift at the surface was learned as a heading bias the glider does not have.
The heading bias is the angle from the through-water motion the engine's model predicted
for the dive (flying the list the glider flew, without any bias) to `water`: a compass
error, a steering offset, or whatever the model gets wrong of where the glider points;
flown with it, the replay of sunfish's two months misses by less (README).

Each estimate is a median over the last dives that tell it (`SPEED_WINDOW` for the speed,
`WINDOW` for the times and the heading bias, its weighted toward the latest when that foretold
the last dives better: a bias that drifts); until
`MIN_DIVES` are in, the configured value stands (the prior). How far a dive that runs past
its expected time goes is learned too (`overrun_speed_fraction`): the slope of the whole
dives' through-water distance against their time underwater, as a fraction of the speed.
A glider that runs long because it makes more yos flies on at its speed (1, the prior); one
whose pump sank it more slowly made the same yos and went no further (0): sunfish's whole
dives run 9.6 to 12 h as its autoballast moves `c_dive_bpump` (r 0.86 with the time) and
cover 9 km whatever their time (r -0.06; the speed, -0.57). The speed is then what the
dives flew over the time the model gives them (their time, up to the expected one, and the
fraction of it past that). The times (between fixes, at the surface) are
told by every dive but an abort (its end is one or its start: the glider did not fly its
list all dive) and a reconnect. The speed and the heading bias are told only by those of
them that are not a missed surfacing (far longer than the dives of late), whose glider
estimate is there, fresh (not older than the dive), not the firmware's 0, 0 before its
first and not faster than the glider, that the model had run straight (not reaching
its waypoint, turning, holding station: on a virtual mooring most dives) and that did not
fly far off the model's course (not the list the model flew: a waypoint or an upload it
did not know of). Kept apart on
purpose: the times must never wait on the speed, since a dive is measured against its
prediction only when it is about as long as predicted, and a dive not measured tells no
speed (learned together, a few short dives in a row once froze the interval short, and no
longer dive was measured again).

Pure: fixes and estimates in, an estimate out; the cycle, status and the replay read it.
"""
from __future__ import annotations

import math
import statistics
from dataclasses import dataclass, field, replace

from engine.geo import LocalFrame

WINDOW = 10                  # the last this many usable dives make the times and the heading bias
SPEED_WINDOW = 20            # ... the speed: its spread from dive to dive does not persist (sunfish: lag-1 r 0.08)
BIAS_MEMORY = 3.0            # the heading bias drifts (sunfish: lag-1 r 0.48): each older dive counts e^(-1/3) less
OVERRUN_WINDOW = 40          # the last this many usable dives tell how far a dive that runs long goes
OVERRUN_SPREAD_S = 600.0     # ... when their times spread this much (standard deviation), MIN_OVERRUN_DIVES or more
MIN_OVERRUN_DIVES = 5
WHOLE_DIVE = 0.8             # a dive at least this fraction of the usual time underwater is a whole one
OFF_COURSE_DEG = 45.0        # a dive this far off the model's course flew another list than the model did
MIN_DIVES = 3                # fewer: the configured values stand
DIVE_DELAY_S = 60.0          # from the glider's last dialog at the surface to its dive (one printout cycle)
LONGEST_DIVE = 1.5           # a dive this many times the median interval hides a missed surfacing
SHORTEST_DIVE_S = 3600.0     # a "dive" shorter than this is a reconnect or a surfacing cut short
STRAIGHT_RUN = 0.9           # a dive tells the speed when the model had it run at least this much of it straight


@dataclass(frozen=True)
class Fix:
    """One trusted surfacing, as the learner needs it."""

    time_s: float                              # the GPS fix, POSIX s
    lat: float
    lon: float
    current: tuple[float, float] | None = None  # the glider's estimate for the dive that ended here (m/s)
    current_age_s: float | None = None          # how old that estimate was when reported
    last_dialog_s: float | None = None          # its latest dialog at this surfacing: still up then
    abort_s: float | None = None                # its ABORT HISTORY's last abort (POSIX s), as reported here
    heading_miss_deg: float | None = None       # the water motion's bearing less the unbiased model's, this dive
    run_fraction: float | None = None           # the model's through-water distance / (speed x time), this dive
    miss_m: float | None = None                 # how far this fix landed from the engine's prediction of it
    surface_drift_m: tuple[float, float] | None = None   # the flow's carry at the surface before this dive (m)


@dataclass(frozen=True)
class Dive:
    """One dive between two fixes, and what it says (or why it says nothing)."""

    start: Fix
    end: Fix
    surface_s: float                 # time at the surface after `start`
    underwater_s: float
    speed_mps: float | None = None
    heading_bias_deg: float | None = None
    skipped: str | None = None       # why it tells not the speed (None: it does)
    timed: bool = False              # it tells the times: between fixes and at the surface

    @property
    def distance_m(self) -> float:
        """Its through-water run (0 when it tells no speed)."""
        return (self.speed_mps or 0.0) * self.underwater_s


@dataclass(frozen=True)
class VehicleEstimate:
    """What the engine believes of the vehicle now, and where each number comes from."""

    speed_mps: float
    interval_s: float                # fix to fix: what the next fix's time is predicted with
    surface_s: float                 # at the surface after a fix, before diving
    heading_bias_deg: float          # median angle from the steered bearing to the through-water motion
    dives: int                       # usable dives the speed is learned from (0: the configured value)
    learned: bool                    # MIN_DIVES or more told the speed
    skipped: tuple[tuple[float, str], ...] = field(default=())   # (the dive's end fix time, why), newest last
    miss_p90_m: float = 0.0          # the last WINDOW predictions' misses, 90th percentile (0: none yet)
    timed: bool = False              # MIN_DIVES or more told the times (else the configured ones)
    overrun_speed_fraction: float = 1.0   # past its expected time a dive flies on at this fraction of the speed

    @property
    def underwater_s(self) -> float:
        return max(self.interval_s - self.surface_s, 0.0)

    def line(self) -> str:
        """The pilot's one line: `speed 0.24 m/s from the last 10 dives (...)`."""
        if not self.learned:
            every = f"a fix every {self.interval_s / 3600:.1f} h" if self.timed else \
                f"a surfacing every {self.interval_s / 3600:.1f} h as configured"
            return (f"speed {self.speed_mps:.2f} m/s as configured, {every} ({self.dives} usable "
                    f"dive{'s' if self.dives != 1 else ''} for the speed so far, {MIN_DIVES} needed)")
        late = "" if self.overrun_speed_fraction == 1.0 else \
            f", a dive running long flying on at {self.overrun_speed_fraction:.0%} of it"
        return (f"speed {self.speed_mps:.2f} m/s from the last {self.dives} dives (a fix every "
                f"{self.interval_s / 3600:.1f} h, {self.surface_s / 60:.0f} min at the surface, heading "
                f"{self.heading_bias_deg:+.0f} deg off the model's{late}; its fixes within {self.miss_p90_m:.0f} m "
                "of the predictions, p90)")

    def to_json(self) -> dict:
        return {"speed_mps": round(self.speed_mps, 4), "interval_h": round(self.interval_s / 3600, 3),
                "surface_min": round(self.surface_s / 60, 2), "underwater_h": round(self.underwater_s / 3600, 3),
                "heading_bias_deg": round(self.heading_bias_deg, 2), "dives": self.dives, "learned": self.learned,
                "timed": self.timed, "overrun_speed_fraction": round(self.overrun_speed_fraction, 3),
                "miss_p90_m": round(self.miss_p90_m, 1),
                "skipped": [{"time_s": t, "why": why} for t, why in self.skipped], "line": self.line()}

    def model(self, prior):
        """The engine's glider model (`engine.gplan.model.GliderModel`) with what was learned."""
        out = replace(prior, track_uncertainty_m=self.miss_p90_m)
        if self.timed:
            out = replace(out, surface_time_s=self.surface_s, surfacing_interval_s=max(self.underwater_s, 60.0))
        if self.learned:
            out = replace(out, speed_mps=self.speed_mps, heading_bias_deg=self.heading_bias_deg,
                          overrun_speed_fraction=self.overrun_speed_fraction)
        return out


def dives(fixes: list[Fix], *, prior_interval_s: float, prior_surface_s: float, prior_speed_mps: float) -> list[Dive]:
    """Every dive between consecutive fixes (oldest first), measured or skipped with the reason."""
    ordered = sorted(fixes, key=lambda f: f.time_s)
    out, recent = [], []
    for a, b in zip(ordered, ordered[1:]):
        dt = b.time_s - a.time_s
        if dt >= SHORTEST_DIVE_S:
            recent = (recent + [dt])[-WINDOW:]
        # usual: the dives of late, this one among them (a glider sent on longer dives is soon usual again)
        typical = statistics.median(recent) if recent else prior_interval_s
        surface = (max(a.last_dialog_s - a.time_s, 0.0) + DIVE_DELAY_S) if a.last_dialog_s is not None \
            else prior_surface_s
        surface = min(surface, 0.5 * dt)
        why = _why_not_whole(a, b, dt)
        dive = Dive(a, b, surface, dt - surface, timed=why is None)
        why = why or _why_no_speed(b, dt, typical, prior_speed_mps)
        if why is None:
            # a heading that swings over the dive (toward a far waypoint from its dead reckoning) runs a chord
            # shorter than its run: the model's prediction of this very dive says how much (the eddy's last
            # dives 0.5 %, which the learner took for a slower glider)
            speed = _speed(a, b, dive.underwater_s) / min(b.run_fraction, 1.0)
            why = None if speed <= 2.0 * max(prior_speed_mps, 0.1) else \
                f"through-water speed {speed:.2f} m/s is not a glider's (a fix or an estimate is wrong)"
            dive = replace(dive, speed_mps=speed, heading_bias_deg=b.heading_miss_deg) if why is None else dive
        out.append(replace(dive, skipped=why) if why else dive)
    return out


def _why_not_whole(a: Fix, b: Fix, dt: float) -> str | None:
    """Why these two fixes are not a whole dive (None: they are, and tell the times; a missed surfacing
    now and then among them moves a median little)."""
    aborts = {t for t in (a.abort_s, b.abort_s) if t is not None}
    if any(a.time_s <= t <= b.time_s for t in aborts):
        return "the glider aborted between these fixes: it did not fly its list all dive"
    if dt < SHORTEST_DIVE_S:
        return f"{dt / 60:.0f} min between fixes: a reconnect, not a dive"
    return None


def _why_no_speed(b: Fix, dt: float, typical: float, speed: float) -> str | None:
    """Why a whole dive tells not the glider's speed (None: it does)."""
    if dt > LONGEST_DIVE * typical:
        return f"{dt / 3600:.1f} h between fixes against {typical / 3600:.1f} h usually: a missed surfacing"
    if b.current is None:
        return "no current estimate reported for it"
    if b.current == (0.0, 0.0):
        return "the current estimate is 0, 0 (the firmware's value before its first)"
    if b.current_age_s is not None and b.current_age_s > dt:
        return "the current estimate reported is older than the dive"
    if math.hypot(*b.current) > speed:
        return f"the current estimate {math.hypot(*b.current):.2f} m/s is faster than the glider"
    if b.run_fraction is None:
        return "no prediction of it to tell a straight run (the first dive, or a list unknown)"
    if b.run_fraction < STRAIGHT_RUN:
        return (f"the list had it run {b.run_fraction:.0%} of a straight dive (a waypoint reached, a turn, "
                "holding station): its motion says little of its speed")
    if b.heading_miss_deg is not None and abs(b.heading_miss_deg) > OFF_COURSE_DEG:
        return (f"it flew {b.heading_miss_deg:+.0f} deg off the model's course: not the list the model flew (a "
                "waypoint or an upload it did not know of)")
    return None


def water_motion(start: tuple[float, float], end: tuple[float, float], current: tuple[float, float],
                 underwater_s: float, drift: tuple[float, float] | None = None) -> tuple[float, float]:
    """The through-water displacement (east, north metres) from fix `start` to fix `end` (lat, lon): what the
    flow cannot explain, `current` underwater and `drift` (metres, None: none known) at the surface."""
    x, y = (float(v) for v in LocalFrame(*start).to_xy(*end))
    dx, dy = drift if drift is not None else (0.0, 0.0)
    return x - dx - current[0] * underwater_s, y - dy - current[1] * underwater_s


def _speed(a: Fix, b: Fix, underwater_s: float) -> float:
    w = water_motion((a.lat, a.lon), (b.lat, b.lon), b.current, underwater_s, b.surface_drift_m)
    return math.hypot(*w) / underwater_s


def learn(fixes: list[Fix], *, prior_speed_mps: float, prior_interval_s: float, prior_surface_s: float) -> VehicleEstimate:
    """The estimate from a glider's trusted fixes (any order); the priors stand until MIN_DIVES are usable."""
    found = dives(fixes, prior_interval_s=prior_interval_s, prior_surface_s=prior_surface_s,
                  prior_speed_mps=prior_speed_mps)
    told = [d for d in found if d.skipped is None]
    usable = told[-SPEED_WINDOW:]
    timed = [d for d in found if d.timed][-WINDOW:]
    skipped = tuple((d.end.time_s, d.skipped) for d in found if d.skipped is not None)
    misses = sorted(f.miss_m for f in sorted(fixes, key=lambda f: f.time_s)[-WINDOW:] if f.miss_m is not None)
    miss_p90 = misses[min(len(misses) - 1, int(0.9 * len(misses)))] if misses else 0.0
    out = VehicleEstimate(prior_speed_mps, prior_interval_s, prior_surface_s, 0.0, len(usable), False, skipped,
                          miss_p90)
    if len(timed) >= MIN_DIVES:
        out = replace(out, interval_s=statistics.median(d.end.time_s - d.start.time_s for d in timed),
                      surface_s=statistics.median(d.surface_s for d in timed), timed=True)
    if len(usable) >= MIN_DIVES:
        late = overrun_fraction(told[-OVERRUN_WINDOW:])
        expected = out.underwater_s
        biases = [d.heading_bias_deg for d in told if d.heading_bias_deg is not None]
        out = replace(out, speed_mps=statistics.median(d.distance_m / max(flown_s(d.underwater_s, expected, late), 1.0)
                                                       for d in usable),
                      heading_bias_deg=heading_bias(biases) if biases else 0.0, learned=True,
                      overrun_speed_fraction=late)
    return out


def heading_bias(biases: list[float]) -> float:
    """The bias to fly next from the dives' heading misses (oldest first): the median of the last WINDOW, or
    the same weighted toward the latest when that foretold the last WINDOW dives' misses better (a bias that
    drifts, as sunfish's; one steady under the noise of each dive, as gsim's, keeps the plain median)."""
    def missed(estimate) -> float:
        return sum(abs(biases[k] - estimate(biases[max(k - WINDOW, 0):k]))
                   for k in range(max(len(biases) - WINDOW, MIN_DIVES), len(biases)))
    best = min((statistics.median, recent_median), key=missed)    # a tie: the plain median
    return best(biases[-WINDOW:])


def flown_s(underwater_s: float, expected_s: float, late: float) -> float:
    """The time a dive of `underwater_s` flies at full speed: up to the expected time, then `late` of the rest."""
    return min(underwater_s, expected_s) + late * max(underwater_s - expected_s, 0.0)


def overrun_fraction(told: list[Dive]) -> float:
    """How much of its speed a dive that runs long flies on at (0..1): the slope of whole dives' through-water
    distance against their time underwater over their mean speed; 1 (the prior) until their times spread and
    the slope says it clearly (two standard errors from 1: dives whose speeds spread, as gsim's imperfect
    glider's do, make a noisy slope)."""
    if len(told) < MIN_OVERRUN_DIVES:
        return 1.0
    usual = statistics.median(d.underwater_s for d in told)
    whole = [d for d in told if d.underwater_s >= WHOLE_DIVE * usual]
    times, runs = [d.underwater_s for d in whole], [d.distance_m for d in whole]
    if len(whole) < MIN_OVERRUN_DIVES or statistics.pstdev(times) < OVERRUN_SPREAD_S:
        return 1.0
    slope, at = statistics.linear_regression(times, runs)
    spread = sum((r - at - slope * t) ** 2 for t, r in zip(times, runs)) / (len(whole) - 2)
    slope_se = math.sqrt(spread / (statistics.pvariance(times) * len(whole)))
    speed = sum(runs) / sum(times)
    if abs(slope - speed) <= 2.0 * slope_se:
        return 1.0
    return min(max(slope / speed, 0.0), 1.0)


def recent_median(values: list[float]) -> float:
    """The median of `values` (oldest first), each older one weighing e^(-1/BIAS_MEMORY) as much as the next."""
    weights = [math.exp(-(len(values) - 1 - k) / BIAS_MEMORY) for k in range(len(values))]
    ranked = sorted(zip(values, weights))
    half, total = 0.5 * sum(weights), 0.0
    for value, weight in ranked:
        total += weight
        if total >= half:
            return value
    return ranked[-1][0]
