"""Path planning through the forecast: time-dependent A* over a grid in a local metric frame.

Path tracking (`engine.gplan.tracking`) looks only at the flow where the glider is.
This planner considers the whole forecast field over a horizon of days and finds
a time-optimal (or energy-optimal) route around strong flow (docs/navigation.md section 3); the tracker then
follows that route (`engine.gplan.route`).

The grid. Square cells in a `LocalFrame` about the start (east/north metres), the
start on a node; the domain is `AstarSettings.domain` if given, else the operating
area's bounding box, else the start and target's bounding box padded by
`margin_km`. A node is usable when it lies inside the operating area, outside every
exclusion area, and the forecast has a value there at the start (off the mesh, dry
or outside the forecast's box is land to the planner).

The edges. From every node to the nodes `neighbourhood` cells away or less along
every primitive direction: 1 gives 8 headings, 2 gives 16, 3 gives 32, 4 gives 48.
More headings matter: in a cross-current stronger than the glider (|f⊥| > s) the
glider can hold a line only within asin(s/|f|) of straight downstream (0.3 m/s in
0.75 m/s: 23.6°), and 16 headings (26.6° apart) then have no edge across the jet.
An edge's travel time is integrated through time along it: in sub-steps, each crossed
in the closed form for a locally uniform current u sampled at the sub-step's midpoint
(position and time):

    t = |Δx| / (ê·u + sqrt((ê·u)² + s² − |u|²)),

feasible iff the root is real and the denominator positive. In a flow that changes in
time the sub-steps last at most `substep_s` (15 min: a tide's phase must be met when it
is met); in a steady one (`_is_steady`: the forecast the same, to the bit, at
STEADY_PROBES times across the horizon as at the start) they are pieces of at most
PIECE_M (1 km) of the edge, whose time does not matter, each again in SUBPIECES where
the ground speed changes by more than STEEP to a neighbouring piece, is below half the
glider's, or a piece beside it is blocked: 1/speed is steep there (a current that nearly
stops the glider), and a 0.75 m/s jet 8 km wide was crossed 4 % too soon in whole
kilometres (tests/gplan/test_astar.py). The glider's speed s
is its through-water speed times its duty cycle (dive / (dive + surface time)):
at the surface it drifts, so over a surfacing cycle it makes s·dive/(dive+surface)
through the water plus the flow. The flow is never frozen at departure: a plan that
"surfs" a tide it will not meet is faster than physics allows (docs/navigation.md section 3).
An edge that enters unusable cells, meets no forecast value (off the mesh, dry), is
slower than a `1/SLOW_EDGE_FACTOR` of the glider's speed, or ends after the horizon is
dropped. Past the forecast's time span (a 3-day ADCIRC cycle under a 14-day horizon)
the flow counts as zero, as the glider model takes it, and the route's reason says so.

The search. Label-setting in order of key g + h, in buckets of keys (delta-stepping):
every open node whose key is within the bucket is expanded at once, vectorised over
the nodes and all headings, and a node improved within the bucket is expanded again
until none is left in it. h is consistent (no edge's reduced cost is negative), so no
node of a later bucket can improve one of an earlier: the labels are exact for the
grid, as a one-node-at-a-time Dijkstra gives (tests/gplan/test_astar_exact.py), at a
fraction of the Python overhead. h is the largest of four consistent bounds, each made of the forecast's
largest currents over the grid and horizon (`engine.gplan.flow_scan`):
- the distance to the arrival circle / V, V = s + the largest current in the forecast
  over the domain and horizon (no edge is faster than V);
- along each lattice heading, the distance to make good along it at s + the largest
  current component along it (`_heuristic_headings`): across a jet, a node on the side it
  flows toward is as far from the target as the glider alone makes good against it (the
  strong jet's search expands 8,008 nodes, not 12,977);
- the cost of making good the distance along the start-to-target line at s + the largest
  current component along that line, slab by slab across it (`_heuristic_ahead`): across
  a jet that is the glider's own speed, not s + the jet;
- with the time objective in a flow that changes, the same along the line but knowing
  when (`_clock`): at each time the glider makes good at most s + the largest component
  anywhere then, so a tide that helps for six hours and hinders for six counts as that,
  not as its peak all the way. On the jet crossing it is 91 % of the grid's arrival from
  the start, against 58 % for the slab bound: the search expands 8,410 nodes, not 28,647.
The search ends when the goal's label keys no higher than any open node (the goal is
reached by a straight edge from any node within reach of the target circle) and, in a
flow that changes, than any edge still under way.
In a steady flow every edge leaving a bucket's nodes is integrated whole when they are
expanded (`_bands_whole`): all pieces of all its edges in one flow call, and an edge
that would cross an unusable node is never integrated (`_lattice_clear`, once per
search).
In one that changes, edges are integrated lazily (`_bands_lazy`, `_Pool`): each advances
only until its key is known to be past the bucket's top, and is dropped once it can no
longer improve its node; both on the soonest it can arrive from where it is, at s + the
largest current component along its heading anywhere at each time (`_reach`: an edge east
in a tide counts the tide's turning; where the forecast is a tide the same everywhere plus
steady currents, the tide then and the currents near the edge, after the cross-current it
must cancel: `_tiled_reach`). A node keyed below the top is expanded at the next
sub-step call, not once every edge is resolved, and an edge whose node has a better label
since it left is dropped (an edge leaves a node when the node is reached). Where a later
start can arrive sooner (a current stronger than the glider) a node reached sooner after
its edges left can then fail to reach a node one of them did: the edge from its new label
is flown to its end (the pool's `check`), and where it gives no label as good, the labels
reached through the old one are dropped and flown again from every expanded neighbour
(`_Labels.unset`), as a one-node-at-a-time Dijkstra never has them (tests/gplan/test_astar_exact.py).
On the jet crossing the buckets integrate 0.62 M sub-steps in 323 calls (1.05 M with the bound
from the largest currents anywhere; s + the largest current all the way, with the route's
smoothing, integrated 2.4 M). A bucket is the cheapest
cost of BUCKET_CELLS cells in both. The flow for the next SUBSTEPS_PER_CALL sub-steps of
every edge under way is sampled in one call (8: each call has a fixed cost; the midpoints are placed
with the edge's last ground speed, 0.01 % early over the jet crossing's route against
placing them again from the speeds found). Whole edges flown on their own (shortcuts,
the route flown in order) take LONG_STEPS sub-steps a call, their midpoints placed again: in a
channel whose flood is three times the glider's the search's placement crossed a gate 1.5 %
early and found a shortcut blocked that 60 s sub-steps fly, and the route flown so, its
shortcuts chosen the search's way, was 7-11 % later after the heading optimisation
(tests/gplan/test_tidal_gate.py). What is done per edge and sub-step (the sub-steps' walk, the pool,
the bounds, the labels, a steady flow's pieces) is compiled (`engine.gplan.kernels`), the flow still
sampled through `FlowInFrame` between. That takes one route on 200 x 200 across the jet crossing from the
16 s of a plain Python A* to about 0.2 s (README, plan time); whole edges in 15 min sub-steps would
integrate twice the sub-steps, and whole edges in pieces of space (times then corrected
by fixed-point iteration) converge slowly over a tide (edges of 10 h: 1 % after three
corrections).

The route. The grid route is straightened where a direct edge (integrated the same
way) arrives no later than the grid's run of edges, twice over, and flown in order from the
start (in a flow that changes, each shortcut is first flown the search's way, a third of the
flow samples, and flown finely only where that finds it blocked or at most SCREEN_SLACK
dearer: on the jet crossing 263 of 1,260 are, and the route is the same to the bit); where
a shortcut that arrives sooner leaves the glider where the next leg cannot be flown then, or
later at the end, it is given up (`_fly_in_order`); then, with
`refine` > 1, searched again on a grid that many times finer within CORRIDOR_CELLS
coarse cells of it (`plan_route`): finer near the route costs less than finer everywhere.
Then, with `optimise_headings` (the default), the glider's own heading dive by dive is
optimised on its real schedule through the same flow (`engine.gplan.refine`): the grid
route is only the first guess, so a coarse grid is enough (README, "Path planning").

Speeds and energy. `speeds_mps` lets every edge be flown at one of a few through-water
speeds (each edge is integrated once per speed); the route's legs keep the speed
chosen and every route reports its energy, `power.mean_w(v) x time` per leg
(engine/glider/energy.py: hotel load + propulsion growing with v³, averaged over the
surfacing cycle). `objective: energy` minimises that energy within the horizon: labels
cost joules and carry the time they are reached (the flow and the horizon depend on
it); the heuristic is the distance x min over speeds of P(v) / (s(v) + the largest
current), consistent for the same reason as the time one. Label-setting on joules is
exact in a steady flow but not in a time-varying one (not FIFO: `_Search.run`), so
the energy objective keeps the least energy of a few searches (`_energy_search`),
never more than the best single speed flown time-optimally. At one speed the energy
route is the time route. The loop can fly only the glider's one speed (a goto file
cannot command a speed), so config validation refuses other speeds with `planner:
astar`; several speeds are `genios route`'s.

When no path exists within the horizon the route says so and why: where the
reachable set ends (its closest node to the target and when it was reached), and
how many edges each cause blocked. It never returns nothing silently.
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np

from engine.flow.base import FlowStatus
from engine.geo import LocalFrame
from engine.glider.energy import SLOCUM, SlocumPower
from engine.glider.flow_frame import FlowInFrame
from engine.gplan.flow_scan import FLOW_SCAN_NODES, FLOW_SCAN_STEP_S, probe_times, scan_sampled, scan_split, \
    split_parts
from engine.gplan.model import GliderModel
from engine.gplan.rules import _inside
from engine.checks.safety import SafetyRules
from engine.schema import check_record, field_defaults
from engine.settings.astar import AstarFields

SLOW_EDGE_FACTOR = 8.0      # an edge slower than speed / this is dropped (the route is never optimistic)
BUCKET_CELLS = 1.0          # a bucket of the search: the keys within the cheapest cost of this many cells
FLOW_MARGIN = 1.02          # the scan's largest currents (engine.gplan.flow_scan) taken 2 % higher
SPREAD_MARGIN = 0.1         # ... and a component along a heading by this much of how much it varies across the
                            # nodes (a Gaussian jet sampled every 0.6 of its e-folding width misses 8.6 % of its
                            # peak between them; without it a 3 km eddy on 3 km cells was searched 0.1 % late and
                            # narrow tidal streams later: tests/gplan/test_astar_exact.py)
FLOW_MARGIN_CROSS = 0.02    # the cross-current an edge must cancel (`_tiled_reach`): its range widened by this much
                            # of the largest current (what the scan misses between its times)
TILE_QUANTUM_MPS = 0.001    # ... each tile's currents rounded outward to this, so that tiles alike share a bound ...
TILE_CLASSES = 1024         # ... and no more bounds than this (else the whole grid's)
SUBSTEPS_PER_CALL = 8       # in a flow that changes in time, sub-steps integrated per flow call
LONG_STEPS = 32             # ... and per call of a few whole edges (shortcuts, the route flown in order), ...
LONG_CORRECTIONS = 2        # ... their midpoints placed again this many times from the speeds found (1: +0.1 %
                            # on the tidal gate, its shortcuts chosen otherwise)
PIECE_M = 1000.0            # in a steady flow an edge is integrated in pieces of at most this length (any grid) ...
SUBPIECES = 4               # ... and a piece in this many where the ground speed changes fast or is slow:
STEEP = 0.1                 # by more than this fraction to a neighbouring piece, or below half the glider's speed
LAND_SAMPLES_PER_CELL = 8   # an edge is checked for unusable nodes this often a cell
_OK, _OUT_OF_TIME = int(FlowStatus.OK), int(FlowStatus.OUT_OF_TIME)   # read once (an enum member costs a lookup)
NOT_SOONER = "headings not optimised (no sooner)"   # the note on a refinement refused (gplan.route reads it)
PREVIOUS_FAN_DEG = (1.0,)   # the last plan's route, already refined, is refined again in this fan only
CORRIDOR_CELLS = 4          # the refined search stays within this many coarse cells of the coarse route
SMOOTH_LOOKAHEAD = 16       # grid points a shortcut may skip
PROGRESS_INDEX = 256       # a _Progress row's distances indexed this finely (where to start looking one up)
SCREEN_SLACK = 0.03         # a shortcut is flown finely if the search's integration finds it at most this much dearer
                            # than the route (their difference: 1.4 % at the 99th percentile in a tidal channel)
LAMBDA_DOUBLINGS = 6        # the price on time is raised 4x at most this many times (route late) ...
LAMBDA_BISECTIONS = 2       # ... then bisected this many times
BEYOND_FORECAST = "past the forecast's end the route assumes no current"
# Where a later start arrives sooner (a stream stronger than the glider) a grid leg flown from another time than its
# label left (a shortcut before it arrived sooner, or the route's finer integration drifted), or crossed by the
# search's coarser integration at the edge of what the glider can cross, may not fly (docs/navigation.md, section 3)
UNFLOWN = ("; {} of its legs cannot be flown from when the glider gets there (a current stronger than the glider "
           "then, which the search's edge, leaving at another time or integrated more coarsely, did not meet): the "
           "route keeps the search's times there")
MAX_SPEEDS = 6              # speeds the route may choose from (each multiplies the edges)
MAX_BACKTRACKS = 16         # shortcuts given up, flying the smoothed route in order, before its own legs are kept
LATE_SLACK = 1e-3           # ... a flight later than the grid's labels by no more than this fraction is the two
                            # integrations' difference (the route's finer: the labels 0.01 % early on the jet
                            # crossing, 0.24 % on the tidal gate), not a shortcut's harm: its own legs are not flown

_A = field_defaults(AstarFields)   # the section's defaults, written once


class _Kernels:
    """engine.gplan.kernels, imported when a search first needs it: numba takes most of a second to import, and
    most processes that import this module (to read a config's astar section) never search."""

    def __getattr__(self, name):
        from engine.gplan import kernels as compiled
        value = getattr(compiled, name)
        setattr(self, name, value)      # found directly from now on
        return value


kernels = _Kernels()
# a `_Progress.table` where there is no reach or clock: the kernels take one, and never read it
_NO_TABLE = (np.zeros((1, 2)), np.zeros((1, 2)), 0.0, 1.0, np.zeros((1, 1), dtype=np.int64), np.ones(1))

# edge blocking causes, for the pilot
BLOCKED_CURRENT, BLOCKED_LAND, BLOCKED_SLOW, BLOCKED_HORIZON = 1, 2, 3, 4
CAUSES = {BLOCKED_CURRENT: "a current stronger than the glider", BLOCKED_LAND: "unusable cells (land, "
          "outside the operating area or the forecast, exclusion areas)", BLOCKED_SLOW: "too slow",
          BLOCKED_HORIZON: "beyond the horizon"}


@dataclass(frozen=True)
class AstarSettings:
    """mission.astar as the planner reads it; defaults and ranges are the section's (AstarFields)."""

    cells: int = _A["cells"]                   # grid cells along the domain's longer side
    neighbourhood: int = _A["neighbourhood"]   # hops of up to this many cells: 1 -> 8, 2 -> 16, 3 -> 32, 4 -> 48 headings
    objective: str = _A["objective"]
    horizon_days: float = _A["horizon_days"]
    margin_km: float = _A["margin_km"]         # padding around start and target when no domain or operating area
    domain: tuple[float, float, float, float] | None = None   # (lat_min, lat_max, lon_min, lon_max)
    substep_s: float = 900.0
    refine: int = _A["refine"]                 # search again this many times finer near the route found (1: off)
    speeds_mps: tuple[float, ...] | None = None   # speeds the route may choose per edge (None: the glider's)
    optimise_headings: bool = _A["optimise_headings"]  # then the glider's heading dive by dive, continuously (engine.gplan.refine)

    def __post_init__(self):
        check_record(AstarFields, {"cells": int(self.cells), "neighbourhood": int(self.neighbourhood),
                                   "objective": self.objective, "horizon_days": float(self.horizon_days),
                                   "margin_km": float(self.margin_km), "refine": int(self.refine),
                                   "optimise_headings": bool(self.optimise_headings),
                                   "speeds_mps": None if self.speeds_mps is None
                                   else [float(v) for v in self.speeds_mps]}, "astar")
        if not 0 < self.substep_s <= 900:
            raise ValueError(f"astar substep_s must be in (0, 900], got {self.substep_s!r}")
        if self.speeds_mps is not None:
            object.__setattr__(self, "speeds_mps", tuple(sorted(set(float(v) for v in self.speeds_mps))))

    @property
    def headings(self) -> int:
        return len(directions(int(self.neighbourhood)))


@dataclass(frozen=True)
class Route:
    """A planned route: (lat, lon, time_s) points from the start to the target's circle, or why there is none."""

    feasible: bool
    reason: str
    points: tuple[tuple[float, float, float], ...]   # lat, lon, POSIX s; the last is the target itself
    arrival_s: float | None                          # when the grid route reaches the target's circle
    start_time_s: float
    compute_s: float
    expanded: int                                    # nodes expanded
    cells: tuple[int, int]                           # grid nodes (east, north)
    cell_m: float
    headings: int
    max_flow_mps: float
    blocked: dict = field(default_factory=dict)      # cause -> edges blocked
    objective: str = "time"
    energy_j: float | None = None                    # the glider's energy flying it (engine.glider.energy)
    leg_speeds_mps: tuple[float, ...] = ()           # through-water speed of each leg (points[i] to points[i + 1])
    per_dive: bool = False                           # its points are where the glider dives and surfaces (refine)
    refine_s: float = 0.0                            # of compute_s, the heading optimisation's
    grid_points: tuple[tuple[float, float, float], ...] = ()   # the grid's own route, before its shortcuts
    declined: Route | None = None   # its headings optimised, not sooner than this grid route's own arrival
    turn: tuple | None = None       # (turn point, waypoint after it), (lat, lon): its first dive turns (gplan.turn)

    @property
    def cost(self) -> float | None:
        """What the route minimised: arrival (s) or energy (J)."""
        return self.energy_j if self.objective == "energy" else self.arrival_s

    @property
    def energy_kj(self) -> float | None:
        return None if self.energy_j is None else self.energy_j / 1000.0

    @property
    def duration_h(self) -> float | None:
        return None if self.arrival_s is None else (self.arrival_s - self.start_time_s) / 3600.0


def directions(radius: int) -> np.ndarray:
    """Primitive integer steps (di, dj) with max(|di|, |dj|) <= radius, sorted by angle."""
    out = [(i, j) for i in range(-radius, radius + 1) for j in range(-radius, radius + 1)
           if (i or j) and math.gcd(abs(i), abs(j)) == 1]
    out.sort(key=lambda d: math.atan2(d[0], d[1]) % math.tau)
    return np.array(out, dtype=np.int64)


def duty_speed(glider: GliderModel, speed_mps=None):
    """Through-water speed averaged over a surfacing cycle (the glider drifts at the surface).

    `speed_mps`: the speed it dives at (default: the glider's).
    """
    cycle = glider.surfacing_interval_s + glider.surface_time_s
    speed = glider.speed_mps if speed_mps is None else speed_mps
    return speed * glider.surfacing_interval_s / cycle


def plan_route(start: tuple[float, float], start_time_s: float, target: tuple[float, float], radius_m: float,
               glider: GliderModel, flow, settings: AstarSettings = AstarSettings(), *,
               rules: SafetyRules | None = None, power: SlocumPower = SLOCUM,
               glider_current: tuple[float, float] | None = None, previous=None) -> Route:
    """The time- (or energy-) optimal grid route from `start` at `start_time_s` to within `radius_m` of `target`.

    The route may choose its through-water speed per edge among `settings.speeds_mps`;
    its energy is `power`'s (engine.glider.energy) whatever the objective.

    With `settings.refine` > 1 the route found is searched again on a grid that many times
    finer, only within CORRIDOR_CELLS coarse cells of it (the finer route is kept when it
    arrives sooner, or uses less energy for the energy objective): most of the fine grid's
    gain at a fraction of its cost.

    `previous`: the (lat, lon, POSIX s) points of the route planned at the last surfacing to
    the same target, a second first guess for the heading optimisation (`_optimise_headings`).
    """
    args = (start, float(start_time_s), target, float(radius_m), glider, flow)
    coarse, settings_used, time_price = _energy_search(args, settings, rules, power)
    route = coarse
    if settings.refine > 1 and coarse.feasible and len(coarse.points) >= 2:
        frame = LocalFrame(float(start[0]), float(start[1]))
        lats = np.array([p[0] for p in coarse.points])
        lons = np.array([p[1] for p in coarse.points])
        corridor = (*frame.to_xy(lats, lons), CORRIDOR_CELLS * coarse.cell_m)
        fine_settings = dataclasses.replace(settings_used, cells=settings.cells * settings.refine, refine=1)
        fine = _Search(*args, fine_settings, rules, power, corridor=corridor, max_flow=coarse.max_flow_mps,
                       time_price=time_price).run()
        total = coarse.compute_s + fine.compute_s
        fine = dataclasses.replace(fine, objective=coarse.objective)
        if fine.feasible and fine.cost <= coarse.cost:
            route = dataclasses.replace(fine, compute_s=total, expanded=coarse.expanded + fine.expanded,
                                        reason=f"{coarse.reason}, refined {settings.refine}x within "
                                               f"{CORRIDOR_CELLS * coarse.cell_m / 1000:.0f} km of its route")
        else:
            route = dataclasses.replace(coarse, compute_s=total)
    if not settings.optimise_headings or not route.feasible or len(route.points) < 2:
        return route
    speeds = sorted(set(route.leg_speeds_mps))
    if len(speeds) == 1:
        return _optimise_headings(route, args, settings, rules, power, speeds[0], glider_current, previous)
    if settings.objective == "energy":
        # never more than a single speed flown time-optimally, its headings optimised too
        for v in settings.speeds_mps:
            single = dataclasses.replace(settings, objective="time", speeds_mps=(v,), refine=1)
            timed = _optimise_headings(_Search(*args, single, rules, power, max_flow=route.max_flow_mps).run(),
                                       args, single, rules, power, v)
            spent = timed.compute_s
            if timed.feasible and timed.energy_j < route.energy_j:
                route = dataclasses.replace(timed, objective="energy", reason=f"{route.reason}; then the "
                                            f"time-optimal route at {v:g} m/s, headings optimised: less energy")
            route = dataclasses.replace(route, compute_s=route.compute_s + spent)
    return route


def _optimise_headings(route: Route, args, settings, rules, power, speed_mps: float,
                       glider_current=None, previous=None) -> Route:
    """The route's headings optimised dive by dive on the glider's schedule (engine.gplan.refine), if sooner.

    `speed_mps`: the one through-water speed the route flies; `glider_current`: the glider's
    own current estimate as it dives (its dead reckoning carries it: `refine.Steering`).
    `previous`: the last surfacing's route (lat, lon, POSIX s) to the same target, refined
    too from where the glider is and kept when it arrives sooner. The refinement narrows
    greedily from its first guess, and from a fix one dive further on along the same route the
    grid's route can lead it into a later basin than the last plan found (the strong jet flown
    in gsim: README, Path planning).
    """
    from engine.gplan.refine import Refiner, Steering, usable_in
    from engine.gplan.rules import RuleFit

    clock = time.perf_counter()
    start, t0, target, radius, glider, flow = args
    if not route.feasible or len(route.points) < 2:
        return route
    glider = dataclasses.replace(glider, speed_mps=float(speed_mps))
    settings = dataclasses.replace(settings, speeds_mps=(float(speed_mps),))
    grid = _Search(start, t0, target, radius, glider, flow, dataclasses.replace(settings, refine=1), rules, power,
                   max_flow=route.max_flow_mps)
    frame = grid.frame
    # the glider steering its far waypoints by dead reckoning, as route tracking will give them
    steering = Steering(RuleFit(grid.rules, frame).budget_m(True), glider_current)
    refiner = Refiner(grid.flow, usable_in(grid), glider, t0, grid.t_end, grid.target_xy, radius, steering)

    def refined(points, **how):
        x, y = frame.to_xy(np.array([p[0] for p in points]), np.array([p[1] for p in points]))
        return refiner.refine((np.asarray(x, float), np.asarray(y, float), np.array([p[2] for p in points])), **how)

    done = refined(route.points)
    if (done is None or not done.arrival_s < route.arrival_s) and len(route.grid_points) > len(route.points):
        # the refinement narrows greedily from its first guess: on the eddy the shortcut route leads it into no
        # sooner basin, the grid's own route (its zigzag, not straightened) into the optimum's
        again = refined(route.grid_points)
        if again is not None and (done is None or again.arrival_s < done.arrival_s):
            done = again
    kept = _ahead(previous, t0, glider.surfacing_interval_s + glider.surface_time_s)
    continued = False
    if kept:
        again = refined(kept, widths=PREVIOUS_FAN_DEG)
        if again is not None and (done is None or again.arrival_s < done.arrival_s):
            done, continued = again, True
    spent = time.perf_counter() - clock
    if done is None:
        return dataclasses.replace(route, compute_s=route.compute_s + spent, refine_s=spent,
                                   reason=_noted(route.reason, "headings not optimised (nothing arrives clear of "
                                                               "unusable cells)"))
    points = []
    for px, py, pt in done.points:
        lat, lon = frame.to_latlon(px, py)
        points.append((float(lat), float(lon), float(pt)))
    dts = np.diff([p[2] for p in points])
    energy = float(np.sum(grid.power[0] * dts))
    source = ", from the last plan's route" if continued else ""
    reason = _noted(route.reason, f"headings optimised dive by dive on the glider's schedule "
                                  f"({(route.arrival_s - t0) / 3600:.2f} h -> {(done.arrival_s - t0) / 3600:.2f} h"
                                  f"{source}, {spent:.1f} s)")
    optimised = dataclasses.replace(route, points=tuple(points), arrival_s=done.arrival_s, reason=reason,
                                    compute_s=route.compute_s + spent, refine_s=spent, energy_j=energy,
                                    leg_speeds_mps=(float(speed_mps),) * (len(points) - 1), per_dive=True)
    if done.arrival_s < route.arrival_s:
        return optimised
    # the grid's own arrival spreads the glider's speed over the cycle and is often sooner than the glider
    # flying it: the glider model flying both decides (engine.gplan.route.plan_astar)
    return dataclasses.replace(route, compute_s=route.compute_s + spent, refine_s=spent, declined=optimised,
                               reason=_noted(route.reason, NOT_SOONER))


def _ahead(points, t0: float, cycle_s: float):
    """The part of a route (lat, lon, POSIX s) still ahead at t0, from the point before it; None if it ends
    within a cycle (nothing left to follow)."""
    if not points or len(points) < 2 or float(points[-1][2]) <= t0 + cycle_s:
        return None
    times = np.array([float(p[2]) for p in points])
    first = max(int(np.searchsorted(times, t0, side="right")) - 1, 0)
    kept = tuple((float(a), float(b), float(c)) for a, b, c in points[first:])
    return kept if len(kept) >= 2 else None


def _noted(reason: str, note: str) -> str:
    """The reason with a note, before what it says about the forecast's end (which stays last)."""
    tail = "; " + BEYOND_FORECAST
    if reason.endswith(tail):
        return f"{reason[:-len(tail)]}; {note}{tail}"
    return f"{reason}; {note}"


def _energy_search(args, settings, rules, power):
    """The least-energy route among a few label-setting searches: (route, its settings, its price on time in W).

    Label-setting on energy with the time carried on each label is not exact in a
    time-varying flow (see `_Search.run`), and the cheapest route in joules alone may
    arrive after the horizon (slow all the way) where a faster one would not. So with
    several speeds the energy objective searches a few ways and keeps the feasible route
    that uses least energy:

    - minimising E + λ·T for λ = 0, ½ P and P (P the slowest speed's power): a price on time
      keeps the labels that arrive earlier, which the flow may reward later; when neither
      arrives within the horizon, λ is raised 4x at a time until one does, then bisected;
    - the time-optimal route at each single speed (FIFO in time, so exact for the grid):
      at one speed energy = power x time, so the energy route never uses more than
      flying the best single speed time-optimally.

    On the jet crossing (config/bench-jet-crossing.yaml, 200 cells, speeds 0.2/0.3/0.4 m/s,
    a 30-day horizon) the E + λ·T searches for λ = 0, 0.5, 1 W used 3676, 3648 and 3659 kJ,
    and with the 20-day horizon λ = 1.53, 2.6 and 3.9 W gave 4023, 4243 and 5283 kJ while
    the time-optimal route at 0.3 m/s alone needs 3691 kJ: the searches are not monotonic
    in λ, which is the size of the approximation in a tide stronger than the slowest
    speed (it blocks that speed at some phases, so the cost to go depends on the time).
    """
    multi = settings.objective == "energy" and len(settings.speeds_mps or ()) > 1
    if not multi:
        return _Search(*args, settings, rules, power).run(), settings, 0.0
    glider = args[4]
    slow = float(power.mean_w(min(settings.speeds_mps), glider))
    tried = []

    def search(st, price):
        r = _Search(*args, st, rules, power, time_price=price).run()
        tried.append((r, st, price))
        return r

    for price in (0.0, 0.5 * slow, slow):
        search(settings, price)
    if not any(r.feasible for r, _, _ in tried):
        lo, hi = slow, 4.0 * slow
        for _ in range(LAMBDA_DOUBLINGS):
            if search(settings, hi).feasible:
                break
            lo, hi = hi, 4.0 * hi
        else:
            hi = None
        if hi is not None:
            for _ in range(LAMBDA_BISECTIONS):
                mid = 0.5 * (lo + hi)
                if search(settings, mid).feasible:
                    hi = mid
                else:
                    lo = mid
    for v in settings.speeds_mps:
        search(dataclasses.replace(settings, objective="time", speeds_mps=(v,)), 0.0)
    clock = sum(r.compute_s for r, _, _ in tried)
    expanded = sum(r.expanded for r, _, _ in tried)
    feasible = [t for t in tried if t[0].feasible]
    if not feasible:
        r, st, price = tried[0]
        return dataclasses.replace(r, compute_s=clock, expanded=expanded), st, price
    r, st, price = min(feasible, key=lambda t: t[0].energy_j)
    how = (f"time priced at {price:.3g} W" if price > 0 else "energy alone") if st.objective == "energy" else \
        f"the time-optimal route at {st.speeds_mps[0]:g} m/s"
    reason = (f"{r.reason}; energy-optimal over speeds {', '.join(f'{v:g}' for v in settings.speeds_mps)} m/s: "
              f"the least energy of {len(tried)} searches ({how})")
    return dataclasses.replace(r, compute_s=clock, expanded=expanded, reason=reason, objective="energy"), st, price


class _Search:
    def __init__(self, start, t0, target, radius_m, glider, flow, settings, rules, power, *, corridor=None,
                 max_flow=None, time_price=0.0):
        self.t_clock = time.perf_counter()
        self.settings, self.glider, self.t0, self.radius = settings, glider, t0, radius_m
        self.t_end = t0 + settings.horizon_days * 86400.0
        self.frame = LocalFrame(float(start[0]), float(start[1]))
        self.flow = FlowInFrame(flow, self.frame)
        self.has_flow = flow is not None
        self.speeds = np.array(settings.speeds_mps or (glider.speed_mps,), dtype=float)
        self.sv = duty_speed(glider, self.speeds)              # each speed averaged over a surfacing cycle
        self.power = np.atleast_1d(power.mean_w(self.speeds, glider)).astype(float)   # W, over a cycle
        # cost per second of each speed: 1 (time) or its power (energy: J)
        # (plus `time_price` W when the energy-only route would arrive after the horizon: _within_horizon)
        self.price = self.power + time_price if settings.objective == "energy" else np.ones(self.speeds.size)
        self.target_xy = tuple(float(v) for v in self.frame.to_xy(float(target[0]), float(target[1])))
        self.rules = rules if rules is not None else SafetyRules()
        self.blocked = {c: 0 for c in CAUSES}
        self.beyond_forecast = 0      # flow samples past the forecast's time span (taken as no current)
        self.pruned = 0               # edges never integrated: they could not have improved their node
        self.unflown = 0              # legs of the route that cannot be flown in order (UNFLOWN)
        self.corridor = corridor
        self.scan = None              # the forecast's largest currents (`_max_flow`; None: given, as a refined search's)
        self._scan_heading = None     # ... the largest component along each lattice heading, margin included
        self._grid(max_flow)

    # --- the grid --------------------------------------------------------------------------

    def _domain_xy(self):
        st = self.settings
        if st.domain is not None:
            lat0, lat1, lon0, lon1 = st.domain
            xs, ys = self.frame.to_xy(np.array([lat0, lat1, lat0, lat1]), np.array([lon0, lon0, lon1, lon1]))
        elif self.rules.operating_area is not None:
            pts = np.array(self.rules.operating_area, dtype=float)
            xs, ys = self.frame.to_xy(pts[:, 0], pts[:, 1])
        else:
            pad = 1000.0 * st.margin_km
            tx, ty = self.target_xy
            xs = np.array([min(0.0, tx) - pad, max(0.0, tx) + pad])
            ys = np.array([min(0.0, ty) - pad, max(0.0, ty) + pad])
        # the start and the target always lie in the grid (a start outside the area is reported, not lost)
        tx, ty = self.target_xy
        return (min(xs.min(), 0.0, tx), max(xs.max(), 0.0, tx), min(ys.min(), 0.0, ty), max(ys.max(), 0.0, ty))

    def _grid(self, max_flow=None):
        x0, x1, y0, y1 = self._domain_xy()
        self.cell = max(x1 - x0, y1 - y0) / int(self.settings.cells)
        self.i0, self.j0 = math.floor(x0 / self.cell + 1e-9), math.floor(y0 / self.cell + 1e-9)
        self.nx = math.ceil(x1 / self.cell - 1e-9) - self.i0 + 1
        self.ny = math.ceil(y1 / self.cell - 1e-9) - self.j0 + 1
        ii, jj = np.meshgrid(np.arange(self.nx), np.arange(self.ny))
        self.node_x = ((ii + self.i0) * self.cell).ravel().astype(float)
        self.node_y = ((jj + self.j0) * self.cell).ravel().astype(float)
        self.n = self.nx * self.ny
        self.start_node = (-self.j0) * self.nx + (-self.i0)
        usable = np.ones(self.n, dtype=bool) if self.corridor is None else self._in_corridor()
        if self.rules.operating_area is not None:
            usable &= _inside(self.node_x, self.node_y, _poly_xy(self.frame, self.rules.operating_area))
        for zone in self.rules.exclusion_areas:
            usable &= ~_inside(self.node_x, self.node_y, _poly_xy(self.frame, zone))
        if self.has_flow:
            idx = np.flatnonzero(usable)
            fu, fv, status = self.flow.sample(self.node_x[idx], self.node_y[idx], np.full(idx.size, self.t0))
            self._start_flow = (fu, fv)      # every usable node's current at the start (`_max_flow`, steady)
            usable[idx] = (status == FlowStatus.OK) | (status == FlowStatus.OUT_OF_TIME)
        self.usable = usable
        self._all_usable = bool(usable.all())          # a rectangle: no edge between its nodes needs a land check
        self.dirs = directions(int(self.settings.neighbourhood))
        self.steady = self._is_steady()
        self.max_flow = self._max_flow() if max_flow is None else float(max_flow)

    def _in_corridor(self) -> np.ndarray:
        """Nodes within the corridor's width of its route (a distance transform of the route drawn on the grid)."""
        from scipy.ndimage import distance_transform_edt

        xs, ys, width = self.corridor
        drawn = np.ones((self.ny, self.nx), dtype=bool)
        for x0, y0, x1, y1 in zip(xs[:-1], ys[:-1], xs[1:], ys[1:]):
            k = max(2, int(math.ceil(2 * math.hypot(x1 - x0, y1 - y0) / self.cell)) + 1)
            i = np.rint(np.linspace(x0, x1, k) / self.cell).astype(np.int64) - self.i0
            j = np.rint(np.linspace(y0, y1, k) / self.cell).astype(np.int64) - self.j0
            ok = (i >= 0) & (i < self.nx) & (j >= 0) & (j < self.ny)
            drawn[j[ok], i[ok]] = False
        return (distance_transform_edt(drawn) * self.cell <= width).ravel()

    def _scan_nodes(self):
        """About FLOW_SCAN_NODES x FLOW_SCAN_NODES points spread over the grid (x, y), `_scan_spacing` apart: every
        few nodes, or on a grid of fewer nodes a side, between them too (the edges' sub-steps meet a current
        between the nodes: a 3 km jet between nodes 7.5 km apart was missed, and edges arrived sooner than
        bounded, tests/gplan/test_astar_exact.py)."""
        step = self._scan_spacing() / self.cell
        if step >= 1:
            i, j = np.arange(0, self.nx, int(step)), np.arange(0, self.ny, int(step))
        else:
            i, j = np.arange(0, self.nx - 1 + 1e-9, step), np.arange(0, self.ny - 1 + 1e-9, step)
        ii, jj = np.meshgrid(i, j)
        return ((ii + self.i0) * self.cell).ravel(), ((jj + self.j0) * self.cell).ravel()

    def _scan_spacing(self) -> float:
        """How far apart the scan's points are (m): every few nodes, at most a cell."""
        most = max(self.nx, self.ny)
        if most >= FLOW_SCAN_NODES:
            return self.cell * (most // FLOW_SCAN_NODES)
        return self.cell / math.ceil(FLOW_SCAN_NODES / most)

    def _heuristic_ahead(self, rate):
        """A lower bound on the cost from every node to the target's circle, consistent with every edge; None
        without a scan of its own (a refined search, the heading optimisation: the straight-line bound then).

        Along the line from the start to the target (unit d): to arrive, a route must make good the
        node's distance q ahead of the target along d, less the radius, and it makes good along d at
        most s + the largest current component along d where it is. Those components are the scan's
        largest over the horizon in slabs across d one scan step wide, each slab taking its
        neighbours' too (a point between scan nodes) and the global bound's margin (FLOW_MARGIN - 1 of
        the largest current). So h(q) = the integral from the radius to q of the cheapest cost per
        metre at s + that component: any edge from q1 to q2 < q1 costs at least h(q1) - h(q2). Where the
        current across d is strong and along it weak (a jet across the route) this is the glider's
        own speed, not s + the largest current: the search expands fewer nodes (README, plan time).
        """
        if self.scan is None:
            return None
        along = self.scan.along
        x, y = self._scan_nodes()
        dx, dy = self.scan.d
        tx, ty = self.target_xy
        width = self._scan_spacing()
        q = (tx - x) * dx + (ty - y) * dy
        lo = min(float(np.min(q)), 0.0) - width
        slab = np.floor((q - lo) / width).astype(np.int64)
        count = int(np.max(slab)) + 3
        most = np.zeros(count)
        np.maximum.at(most, slab, np.maximum(along, 0.0))
        best = self.scan.largest
        # a slab's neighbours too (points between scan nodes), with the margin, never above the largest current
        padded = np.concatenate([[most[0]] * 2, most, [most[-1]] * 2])
        near = np.max(np.stack([padded[k:k + count] for k in range(5)]), axis=0)
        near = np.minimum(near * FLOW_MARGIN + (FLOW_MARGIN - 1.0) * best, best * FLOW_MARGIN)
        per_m = np.min(self.price[None, :] / (self.sv[None, :] + near[:, None]), axis=1)
        edges = lo + width * np.arange(count + 1)
        total = np.concatenate([[0.0], np.cumsum(per_m * width)])
        qn = np.append((tx - self.node_x) * dx + (ty - self.node_y) * dy, 0.0)   # the goal: 0
        return np.maximum(np.interp(qn, edges, total) - np.interp(self.radius, edges, total), 0.0)

    def _heuristic_headings(self) -> np.ndarray:
        """A lower bound on the cost from every node to the target's circle, consistent with every edge: along each
        lattice heading e, a route must make good the node's distance to the target along e less the radius, and
        it makes good along e at most s + the largest current component along e (`_fastest`). So across a jet
        flowing north, a node north of the target is as far from it as the glider alone makes good going south.
        """
        if self._scan_heading is None:
            return np.zeros(self.n + 1)      # no scan of its own (a refined search): no better than distance / V
        per_m = np.min(self.price[None, :] / self._fastest(), axis=1)   # the cheapest cost a metre along each
        _, hx, hy = self._lattice_edges()
        tx, ty = self.target_xy
        dx, dy = np.append(tx - self.node_x, 0.0), np.append(ty - self.node_y, 0.0)   # the goal: 0
        h = np.zeros(dx.size)
        for k in range(hx.size):       # a heading at a time: 7 x faster than one (n, 2) @ (2, headings) product
            np.maximum(h, (dx * hx[k] + dy * hy[k] - self.radius) * per_m[k], out=h)
        return h

    def _clock(self):
        """The time bound that knows when (the time objective in a flow that changes, with a scan of its own):
        a `_Clock`, or None.

        To arrive, a route must make good the node's distance ahead of the target along d, less
        the radius (`_heuristic_ahead`), and at time tau it makes good along d at most b(tau) =
        s + the largest current component along d anywhere then: the scan's, the larger at the
        scan's two times either side of tau, with margins for what the scan misses between its
        nodes and times (`_bound_rate`). So from a node at time t the
        route arrives no sooner than the first T with the integral of b from t to T equal to that
        distance; and that is consistent with every edge, which from t to t' makes good at most
        the integral of b from t to t' (a sub-step is crossed with the flow at its midpoint: for a
        current changing smoothly over its quarter hour, its mean over it, within that margin). A
        tide that helps for six hours and hinders for six counts as that, not as its peak all the
        way. As exact as the scan, as the other two bounds are (tests/gplan/test_astar_exact.py).
        """
        scan = self.scan
        if scan is None or self.steady or self.settings.objective != "time" or scan.times.size < 2:
            return None
        s = float(np.max(self.sv))
        rate = self._bound_rate(scan.toward[:, None], scan.spread[:, None], s)
        tx, ty = self.target_xy
        dx, dy = scan.d
        q = np.append((tx - self.node_x) * dx + (ty - self.node_y) * dy - self.radius, 0.0)   # the goal: 0
        return _Clock(_Progress(scan.times, rate, np.full(1, s + self.max_flow), self._span_m()), np.maximum(q, 0.0))

    def _reach(self):
        """How soon an edge under way can arrive, knowing when (a flow that changes, with a scan of its own): a
        `_Reach`, or None.

        At each time an edge makes good along its heading at most s + the largest current
        component along it anywhere then, bounded from the scan's largest along the eight octant
        directions either side (`_between_octants`), with `_bound_rate`'s margins. An edge east
        in a tide then counts the tide's turning, not s + the largest current all the way, and an
        edge that cannot improve its node is dropped (or left) before most of it is integrated.
        Where the forecast is U(t) + N(x), tile by tile (`_tiled_reach`).
        """
        if self.scan is None or self.scan.octants is None or self.steady or self.scan.times.size < 2:
            return None
        if self.scan.split is not None:
            tiled = self._tiled_reach()
            if tiled is not None:
                return tiled
        octants = self.scan.octants
        _, hx, hy = self._lattice_edges()
        along = _between_octants(octants, hx, hy)                 # (time, heading)
        spread = along + _between_octants(octants, -hx, -hy)      # its largest less its smallest
        rows = [self._bound_rate(along, spread, float(v)) for v in self.sv]   # (heading, time) per speed
        lattice = np.stack(rows, axis=1).reshape(len(self.dirs) * self.sv.size, -1)   # row = heading x speeds + k
        return self._reach_of(lattice, np.arange(len(self.dirs))[None, :], np.zeros(self.n, dtype=np.int64))

    def _reach_of(self, rates, classes, tile):
        """A `_Reach` from its bounds' rates (class x speeds + k, interval), and then one row per speed for edges to
        the target's circle (at s + the largest current)."""
        fastest = self.sv + self.max_flow
        goal = np.repeat(fastest[:, None], rates.shape[1], axis=1)
        count = rates.shape[0] // self.sv.size
        progress = _Progress(self.scan.times, np.concatenate([rates, goal]),
                             np.concatenate([np.tile(fastest, count), fastest]), self._span_m())
        return _Reach(progress, classes, tile, count, self.sv.size)

    def _tiled_reach(self):
        """`_reach` for a forecast U(t) + N(x) (`flow_scan.scan_split`), or None where its tiles differ too much.

        Per tile of the scan's nodes and lattice heading: N's largest component along it and its range across it
        over the tile and the eight around it (an edge from the tile stays within them), with margins, each
        rounded outward to TILE_QUANTUM_MPS; tiles alike along a heading share a row (at most TILE_CLASSES rows
        in all, else None). At each time an edge along the heading from the tile makes good at most U's
        component then + N's largest there, after cancelling at least the smallest cross component the two can
        add to. An edge east in a tide far from a jet then counts the cross-tide it must cancel, and not the
        jet's peak (the jet crossing's search integrates 41 % fewer edge-steps).
        """
        uu, uv, nu, nv = self.scan.split
        x, y = self._scan_nodes()
        ni, nj = np.unique(x).size, np.unique(y).size
        lengths, hx, hy = self._lattice_edges()
        spacing = self._scan_spacing()
        size = max(2, math.ceil(float(np.max(lengths)) / spacing - 1e-9) + 1)   # scan nodes a side of a tile
        ti, tj = -(-ni // size), -(-nj // size)

        def over_tiles(value, most):
            """(tile, heading): the largest (most) or smallest of value (node, heading) over the tile and the
            eight around it."""
            fill = -np.inf if most else np.inf
            grid = np.full((tj * size, ti * size, hx.size), fill)
            grid[:nj, :ni] = value.reshape(nj, ni, hx.size)
            tiles = grid.reshape(tj, size, ti, size, hx.size)
            tiles = tiles.max(axis=(1, 3)) if most else tiles.min(axis=(1, 3))
            padded = np.full((tj + 2, ti + 2, hx.size), fill)
            padded[1:-1, 1:-1] = tiles
            around = np.stack([padded[a:a + tj, b:b + ti] for a in range(3) for b in range(3)])
            return (around.max(axis=0) if most else around.min(axis=0)).reshape(tj * ti, hx.size)

        along = np.outer(nu, hx) + np.outer(nv, hy)               # N along each heading at each node
        across = np.outer(nv, hx) - np.outer(nu, hy)              # ... and across it (to its left)
        most, least = over_tiles(along, True), over_tiles(along, False)
        left, right = over_tiles(across, True), over_tiles(across, False)
        width = FLOW_MARGIN_CROSS * self.max_flow + SPREAD_MARGIN * (left - right)
        q = TILE_QUANTUM_MPS
        params = np.stack([np.ceil(most / q), np.ceil((most - least) / q), np.ceil((left + width) / q),
                           np.floor((right - width) / q)], axis=-1)          # (tile, heading, 4), outward
        # tiles alike along a heading share a class: sorted by heading, then by their currents
        keys = np.concatenate([np.tile(np.arange(hx.size), most.shape[0])[:, None],
                               params.reshape(-1, 4).astype(np.int64)], axis=1)          # (tile x heading, 5)
        order = np.lexsort(keys.T[::-1])
        ranked = keys[order]
        first = np.ones(order.size, dtype=bool)
        first[1:] = np.any(ranked[1:] != ranked[:-1], axis=1)
        if np.count_nonzero(first) > TILE_CLASSES:
            return None
        classes = np.empty(order.size, dtype=np.int64)
        classes[order] = np.cumsum(first) - 1
        classes = classes.reshape(most.shape)
        h = np.ascontiguousarray(ranked[first, 0])
        n_along, n_spread, n_left, n_right = (np.ascontiguousarray(c) for c in (ranked[first, 1:] * q).T)
        u_along, u_across = np.outer(hx, uu) + np.outer(hy, uv), np.outer(hx, uv) - np.outer(hy, uu)   # (heading, time)
        rates = kernels.tiled_rates(h, n_along, n_spread, n_left, n_right, u_along, u_across,
                                    np.ascontiguousarray(self.sv, dtype=float), FLOW_MARGIN - 1.0, SPREAD_MARGIN,
                                    self.max_flow)
        # each node's tile: that of the scan node at or before it in both directions (a node on one: that one)
        def scan_index(axis, nodes):
            return np.searchsorted(axis, nodes + 1e-6 * self.cell, side="right") - 1
        si, sj = scan_index(np.unique(x), self.node_x), scan_index(np.unique(y), self.node_y)
        tile = np.minimum(sj // size, tj - 1) * ti + np.minimum(si // size, ti - 1)
        return self._reach_of(rates, classes, tile)

    def _span_m(self) -> float:
        """Further than any route or edge in the grid has to make good."""
        return 2.0 * self.cell * math.hypot(self.nx, self.ny) + 2.0 * self.radius

    def _bound_rate(self, along, spread, s):
        """(row, interval) the fastest an edge or route can make good at speed s along a direction, between each
        two of the scan's times: s + the larger of the largest current component `along` it at the two (time,
        row), with margins for what the scan misses between its times (FLOW_MARGIN - 1 of the component) and
        between its nodes (SPREAD_MARGIN of the component's `spread` across them: a current the same
        everywhere peaks at no point between them), never above the largest current nor below 0.001 s."""
        near = np.maximum(along[:-1], along[1:])
        near = near + (FLOW_MARGIN - 1.0) * np.abs(near) + SPREAD_MARGIN * np.maximum(spread[:-1], spread[1:])
        return np.maximum(s + np.minimum(near, self.max_flow), 1e-3 * s).T

    def _fastest(self) -> np.ndarray:
        """(heading, speed): the fastest ground speed an edge along a lattice heading can make at each speed: s +
        the largest current component along it (the scan's, SPREAD_MARGIN included, and FLOW_MARGIN - 1 of the
        largest current), never above s + the largest current."""
        along = self._scan_heading
        best = self.max_flow / FLOW_MARGIN
        cap = np.full(len(self.dirs), self.max_flow) if along is None else \
            np.minimum(np.maximum(along, 0.0) + (FLOW_MARGIN - 1.0) * best, self.max_flow)
        return self.sv[None, :] + cap[:, None]

    def _max_flow(self) -> float:
        """The largest current (FLOW_MARGIN included) and the scan the bounds are made of (`engine.gplan.flow_scan`)."""
        if not self.has_flow:
            return 0.0
        x, y = self._scan_nodes()
        times = np.array([self.t0]) if self.steady else np.arange(self.t0, self.t_end + 1.0, FLOW_SCAN_STEP_S)
        tx, ty = self.target_xy
        dist = math.hypot(tx, ty)
        d = (tx / dist, ty / dist) if dist > 0 else (1.0, 0.0)
        scan = None
        if not self.steady:    # a tide without gradients plus steady parts: no sampling everywhere at every time
            parts = split_parts(self.flow.flow, self.frame, x, y, self.t0, probe_times(self.t0, self.t_end))
            scan = None if parts is None else scan_split(*parts, x, y, times, d, octants=True)
        if scan is None:
            scan = scan_sampled(self.flow, x, y, times, d, octants=not self.steady)
        self.scan = scan
        _, hx, hy = self._lattice_edges()
        if self.steady:   # one time: the largest current component along each lattice heading (`_fastest`), on
            # every usable node too (the scan's nodes are 4 cells apart: it missed 6 % of a 0.75 m/s jet's peak)
            fu, fv = self._start_flow
            u, v = np.concatenate([scan.first[0], fu]), np.concatenate([scan.first[1], fv])
            along, against = np.empty(hx.size), np.empty(hx.size)
            for k in range(hx.size):    # a heading at a time (`_heuristic_headings`): 4 x faster than all at once
                toward = hx[k] * u + hy[k] * v
                along[k], against[k] = np.max(toward), -np.min(toward)
        else:             # ... over the horizon, bounded between the octants
            most = np.max(scan.octants, axis=0)[None, :]
            along, against = _between_octants(most, hx, hy)[0], _between_octants(most, -hx, -hy)[0]
        # and between the nodes sampled, SPREAD_MARGIN of how much it varies across them
        self._scan_heading = along + SPREAD_MARGIN * (along + against)
        return scan.largest * FLOW_MARGIN

    def _cell_of(self, x, y) -> np.ndarray:
        """The node nearest each point (-1 outside the grid)."""
        i = np.rint(x / self.cell).astype(np.int64) - self.i0
        j = np.rint(y / self.cell).astype(np.int64) - self.j0
        inside = (i >= 0) & (i < self.nx) & (j >= 0) & (j < self.ny)
        return np.where(inside, j * self.nx + i, -1)

    # --- edges -----------------------------------------------------------------------------

    def _is_steady(self) -> bool:
        """Does the forecast look the same at STEADY_PROBES times across the horizon as at the start?

        On the scan's nodes, to the bit (statuses too): then an edge's time does not depend on
        when it is flown and it is integrated whole (`_integrate`); any difference, and edges
        are integrated through time (`_substep`). The probes are spread by the golden ratio
        so that no period of a tide or a forecast's records lands on all of them.
        """
        if not self.has_flow:
            return True
        x, y = self._scan_nodes()
        u0, v0, s0 = self.flow.sample(x, y, np.full(x.size, self.t0))
        times = probe_times(self.t0, self.t_end)
        u, v, s = self.flow.sample(np.tile(x, times.size), np.tile(y, times.size), np.repeat(times, x.size))
        return bool(np.array_equal(u, np.tile(u0, times.size)) and np.array_equal(v, np.tile(v0, times.size))
                    and np.array_equal(s, np.tile(s0, times.size)))

    def _lattice_clear(self) -> np.ndarray:
        """(node, heading) -> the edge from that node along that heading stays on usable nodes.

        Every edge is looked at LAND_SAMPLES_PER_CELL times a cell; the nodes nearest those
        points are the same offsets from every node along a heading, so this is a few shifted
        copies of the usable mask, once per search.
        """
        if self._all_usable:      # the grid is a rectangle: every edge between its nodes stays on it
            return np.ones((self.n, len(self.dirs)), dtype=bool)
        usable = self.usable.reshape(self.ny, self.nx)
        out = np.empty((self.n, len(self.dirs)), dtype=bool)
        for k, (di, dj) in enumerate(self.dirs.tolist()):
            q = max(1, math.ceil(LAND_SAMPLES_PER_CELL * math.hypot(di, dj)))
            f = (np.arange(q) + 0.5) / q
            ok = usable.copy()
            for oi, oj in set(zip(np.rint(f * di).astype(int).tolist(), np.rint(f * dj).astype(int).tolist())):
                shifted = np.zeros_like(usable)     # shifted[j, i] = usable[j + oj, i + oi], off the grid unusable
                j0, j1, i0, i1 = max(0, -oj), min(self.ny, self.ny - oj), max(0, -oi), min(self.nx, self.nx - oi)
                if j0 < j1 and i0 < i1:
                    shifted[j0:j1, i0:i1] = usable[j0 + oj:j1 + oj, i0 + oi:i1 + oi]
                ok &= shifted
            out[:, k] = ok.ravel()
        return out

    def _segment_clear(self, x0, y0, ex, ey, length) -> np.ndarray:
        """Segments (any heading and length) that stay on usable nodes, looked at as often as the lattice's edges."""
        if self._all_usable:      # the grid's own points are joined (nodes, the target): a segment stays on it
            return np.ones(x0.size, dtype=bool)
        q = np.maximum(np.ceil(LAND_SAMPLES_PER_CELL * length / self.cell), 1).astype(np.int64)
        e = np.repeat(np.arange(x0.size), q)
        d = (np.arange(e.size) - np.repeat(np.cumsum(q) - q, q) + 0.5) / q[e] * length[e]
        cell = self._cell_of(x0[e] + ex[e] * d, y0[e] + ey[e] * d)
        bad = cell < 0
        bad[~bad] = ~self.usable[cell[~bad]]
        return np.bincount(e[bad], minlength=x0.size) == 0

    def _integrate(self, x0, y0, t0, ex, ey, length, s, deadline=None):
        """In a steady flow: arrival times and causes (0: arrived; inf and the cause if blocked) of whole edges.

        Each edge at (duty) speed s is cut into equal pieces of at most PIECE_M, each
        crossed in the closed form with the flow at its midpoint (the steep ones again in
        SUBPIECES); the flow does not change in time (`_is_steady`), so every piece of
        every edge is sampled in one call, at the time the edge leaves. Edges still under
        way at `deadline` (per edge) are given up (inf). Whether the edge stays on usable
        nodes is the caller's (`_lattice_clear`, `_segment_clear`).
        """
        m = x0.size
        s = np.ascontiguousarray(np.broadcast_to(np.asarray(s, dtype=float), (m,)))   # one speed or one per edge
        t0 = np.ascontiguousarray(np.broadcast_to(np.asarray(t0, dtype=float), (m,)))
        px, py, pt, first, count, edge, step, along = kernels.pieces(x0, y0, t0, ex, ey, length, PIECE_M)
        u, v, status = self._sample(px, py, pt)
        tau, ok, steep = kernels.piece_times(u, v, ex, ey, s, edge, first, count, step, STEEP)
        # where the ground speed changes fast along the edge or is slow (1/speed steep: by a current that nearly
        # stops the glider) the midpoint is not enough: those pieces again, in SUBPIECES parts
        j = np.flatnonzero(steep)
        if j.size:
            status = status.copy()
            qx, qy = kernels.subpieces(j, x0, y0, ex, ey, edge, step, along, SUBPIECES)
            su, sv, sst = self._sample(qx, qy, np.repeat(pt[j], SUBPIECES))
            kernels.subpiece_times(j, su, sv, sst, ex, ey, s, edge, step, SUBPIECES, tau, ok, status)
        arrival, cause, late = kernels.edge_times(tau, ok, status, t0, length, s, first, count, self.t_end,
                                                  SLOW_EDGE_FACTOR, _OK, _OUT_OF_TIME, BLOCKED_LAND,
                                                  BLOCKED_CURRENT, BLOCKED_SLOW, BLOCKED_HORIZON)
        self.beyond_forecast += late
        if deadline is not None:
            arrival[arrival > deadline] = np.inf
        return arrival, cause

    def _sample(self, x, y, t):
        """The forecast at (x, y, t) as the kernels take it: float u and v, int8 statuses (one compiled version of
        each, whatever the forecast's own types)."""
        u, v, status = self.flow.sample(x, y, t)
        return (np.ascontiguousarray(u, dtype=float), np.ascontiguousarray(v, dtype=float),
                np.ascontiguousarray(status, dtype=np.int8))

    def _substep(self, x0, y0, ex, ey, rem, t, w, s, steps=SUBSTEPS_PER_CALL, corrections=0):
        """Up to `steps` sub-steps of edges at (duty) speeds s: (distance made, time after, ground speed,
        finished, cause).

        Each sub-step is crossed in the closed form with the flow at its midpoint in space
        and time. The flow for the next few sub-steps is sampled in one call, at midpoints
        placed with the ground speed the edge had so far (metres off where the sub-step
        really is, against flow scales of kilometres); times are exact. With `corrections`
        the midpoints are placed again that many times with the ground speeds just found,
        each sub-step's after the ones before it, and the flow sampled there (for a few
        edges flown over many sub-steps in one call: `_cross_lazy`).
        """
        sub = float(self.settings.substep_s)
        if not (type(s) is np.ndarray and s.shape == x0.shape):     # the pool's and `_cross_lazy`'s already are
            s = np.broadcast_to(np.asarray(s, dtype=float), x0.shape)
        s = np.ascontiguousarray(s, dtype=float)
        px, py, pt = kernels.midpoints(x0, y0, ex, ey, rem, t, w, sub, steps)
        for _ in range(corrections):
            u, v, _status = self._sample(px, py, pt)
            px, py, pt = kernels.placed_again(u, v, x0, y0, ex, ey, s, rem, t, w, sub, steps)
        u, v, status = self._sample(px, py, pt)
        made, t_out, w_out, fin, cause, late = kernels.walk(
            u, v, status, px, py, ex, ey, s, rem, t, w, sub, steps, self.usable, float(self.cell), float(self.i0),
            float(self.j0), self.nx, self.ny, _OK, _OUT_OF_TIME, BLOCKED_LAND, BLOCKED_CURRENT)
        self.beyond_forecast += late
        return made, t_out, w_out, fin, cause

    def _speed_guess(self, ex, ey, u, v, s):
        """The closed-form ground speed along (ex, ey) in flow (u, v) at speed s, kept within [s/10, s + |f|]."""
        ex, ey = np.asarray(ex, dtype=float), np.asarray(ey, dtype=float)
        s = np.ascontiguousarray(np.broadcast_to(np.asarray(s, dtype=float), ex.shape))
        return kernels.speed_guess(ex, ey, np.asarray(u, dtype=float), np.asarray(v, dtype=float), s)

    def cross(self, x0, y0, t0, ex, ey, length, s, deadline=None, coarse=False):
        """Arrival times of edges from (x0, y0) at t0 along unit (ex, ey) for `length` m at (duty) speed s.

        inf and a cause if blocked (an unusable node on the way: BLOCKED_LAND); edges still
        under way at `deadline` (per edge) are given up (inf). `coarse`: in a flow that changes,
        integrated as the search's edges are (a third of the flow samples), not as a route's.
        """
        if not self.steady:
            return self._cross_lazy(x0, y0, t0, ex, ey, length, s, deadline, coarse)
        m = x0.size
        t0 = np.broadcast_to(np.asarray(t0, dtype=float), (m,))
        s = np.asarray(s, dtype=float)
        arrival = np.full(m, np.inf)
        cause = np.full(m, BLOCKED_LAND, dtype=np.int8)
        go = np.flatnonzero(self._segment_clear(x0, y0, ex, ey, length))
        if go.size:
            arrival[go], cause[go] = self._integrate(x0[go], y0[go], t0[go], ex[go], ey[go], length[go],
                                                     s if s.ndim == 0 else np.broadcast_to(s, (m,))[go],
                                                     None if deadline is None else np.asarray(deadline)[go])
        return arrival, cause

    def _cross_lazy(self, x0, y0, t0, ex, ey, length, s, deadline=None, coarse=False):
        """Arrival times of edges from (x0, y0) at t0 along unit (ex, ey) for `length` m at (duty) speed s.

        inf and a cause if blocked; edges still under way at `deadline` (per edge) are given
        up (inf, no cause).
        """
        m = x0.size
        s = np.broadcast_to(np.asarray(s, dtype=float), (m,)).copy()
        arrival = np.full(m, np.inf)
        cause = np.zeros(m, dtype=np.int8)
        d = np.zeros(m)
        t = np.asarray(t0, dtype=float).copy()
        fu, fv, _ = self.flow.sample(x0, y0, t)
        w = self._speed_guess(ex, ey, fu, fv, s)
        limit = t + SLOW_EDGE_FACTOR * length / s
        if deadline is not None:
            limit = np.minimum(limit, deadline)
        act = np.arange(m)
        steps, corrections = (SUBSTEPS_PER_CALL, 0) if coarse else (LONG_STEPS, LONG_CORRECTIONS)
        while act.size:
            made, tn, wn, fin, c = self._substep(x0[act] + ex[act] * d[act], y0[act] + ey[act] * d[act], ex[act],
                                                 ey[act], length[act] - d[act], t[act], w[act], s[act],
                                                 steps, corrections)
            c = np.where((c == 0) & (tn > limit[act]), BLOCKED_SLOW, c)
            c = np.where((c == 0) & (tn > self.t_end), BLOCKED_HORIZON, c).astype(np.int8)
            cause[act] = c
            ok = c == 0
            arrival[act[ok & fin]] = tn[ok & fin]
            go = ok & ~fin
            ga = act[go]
            d[ga] += made[go]
            t[ga] = tn[go]
            w[ga] = wn[go]
            act = ga
        return arrival, cause

    # --- the search ------------------------------------------------------------------------

    def run(self) -> Route:
        """Label-setting on the objective's cost, each label carrying the time it is reached.

        With `objective: time` the cost is the time. With `objective: energy` it is joules:
        every edge at speed v costs P(v) x its travel time (P the glider's power averaged
        over a surfacing cycle, engine.glider.energy), and the label also carries the time
        the node is reached, which the flow, the horizon and every later edge depend on.
        One label per node is then an approximation: in a time-varying flow the cost of
        getting on from a node depends on when the glider gets there (not FIFO in
        energy), so a label with a little more energy but an earlier time, dropped here,
        could finish cheaper (e.g. catching a tide the cheaper label misses) or within the
        horizon when the cheaper one cannot.
        What bounds it: in a steady flow the cost to go does not depend on the time, so the
        labels are exact for the grid (short of the horizon; tested against the closed form
        in uniform flow). In a time-varying one the loss at a node is at most how much the
        cost to go from it varies over the spread of the arrival times being compared,
        which is not known in advance; on the jet crossing it was several per cent
        (`_energy_search`). So `_energy_search` keeps the least energy of a few searches,
        among them each single speed flown time-optimally (FIFO in time, so exact for the
        grid): the energy route never uses more than the best single speed. Ties in energy
        keep the earlier time. An exact search would keep a Pareto set of (energy, time)
        labels per node.
        """
        tx, ty = self.target_xy
        st = self.settings
        if math.hypot(tx, ty) <= self.radius:
            return self._route(True, "already within the target's radius", [(0.0, 0.0, self.t0)], [], self.t0, 0)
        if not self.usable[self.start_node]:
            return self._route(False, "the start is not a usable cell (outside the operating area or the forecast, "
                                      "in an exclusion area, or on land)", [], [], None, 0)
        target_cell = self._cell_of(np.array([tx]), np.array([ty]))[0]
        if target_cell < 0 or not self.usable[target_cell]:
            return self._route(False, "the target is not a usable cell (outside the operating area or the "
                                      "forecast, in an exclusion area, or on land)", [], [], None, 0)
        n, goal = self.n, self.n       # node n is the goal: the target's circle
        # the cheapest cost per metre any edge can have: price / (speed + the largest current)
        rate = float(np.min(self.price / (self.sv + self.max_flow)))
        nx_all = np.append(self.node_x, tx)
        ny_all = np.append(self.node_y, ty)
        dist_goal = np.maximum(np.hypot(nx_all - tx, ny_all - ty) - self.radius, 0.0)
        dist_goal[goal] = 0.0
        h = dist_goal * rate
        ahead = self._heuristic_ahead(rate)
        if ahead is not None:
            h = np.maximum(h, ahead)      # the larger of consistent bounds
        h = np.maximum(h, self._heuristic_headings())
        lab = _Labels(n, self.usable, h, self._clock())
        lab.g[self.start_node] = 0.0
        lab.tg[self.start_node] = self.t0
        lab.key[self.start_node] = lab.key_of(np.array([self.start_node]), np.zeros(1), np.array([self.t0]))[0]
        if self.steady:
            expanded = self._bands_whole(lab, self.cell * rate * BUCKET_CELLS)
        else:
            expanded = self._bands_lazy(lab, self.cell * rate * BUCKET_CELLS)
        g, tg, parent, pk = lab.g, lab.tg, lab.parent, lab.pk
        if not math.isfinite(g[goal]):
            return self._infeasible(tg[:n], expanded)
        chain = [goal]
        while parent[chain[-1]] >= 0:
            chain.append(int(parent[chain[-1]]))
        chain.reverse()
        xs = np.append(self.node_x[chain[:-1]], tx)
        ys = np.append(self.node_y[chain[:-1]], ty)
        ts = tg[chain]
        ks = pk[chain[1:]]                 # leg i (point i to i + 1) flies speed ks[i]
        pts, legs = self._smooth(xs, ys, ts, ks)
        unflown = UNFLOWN.format(self.unflown) if self.unflown else ""
        route = self._route(True, f"{st.headings}-heading A* on {self.nx} x {self.ny} nodes of "
                                  f"{self.cell / 1000:.2f} km" + self._speeds_note() + unflown, pts, legs, pts[-1][2],
                            expanded)
        lat, lon = self.frame.to_latlon(xs, ys)
        return dataclasses.replace(route, grid_points=tuple((float(a), float(b), float(c))
                                                            for a, b, c in zip(lat, lon, ts)))

    def _neighbours(self, nodes, into=False):
        """(node, heading): whether the lattice edge from each of `nodes` (`into`: to it) along that heading ends
        (starts) inside the grid, and the node at its other end (n, the goal's index, where there is none)."""
        sign = -1 if into else 1
        di, dj = sign * self.dirs[:, 0], sign * self.dirs[:, 1]
        vi = (nodes % self.nx)[:, None] + di[None, :]
        vj = (nodes // self.nx)[:, None] + dj[None, :]
        inside = (vi >= 0) & (vi < self.nx) & (vj >= 0) & (vj < self.ny)
        return inside, np.where(inside, nodes[:, None] + (dj * self.nx + di)[None, :], self.n)

    def _lattice_edges(self):
        """Per heading: its length (m) and unit vector."""
        di, dj = self.dirs[:, 0], self.dirs[:, 1]
        lengths = np.hypot(di, dj) * self.cell
        return lengths, di * self.cell / lengths, dj * self.cell / lengths

    def _near_goal(self) -> np.ndarray:
        """Nodes within an edge's reach of the target (a straight edge to its circle leaves them)."""
        tx, ty = self.target_xy
        reach = float(np.max(np.hypot(self.dirs[:, 0], self.dirs[:, 1]))) * self.cell
        return np.hypot(self.node_x - tx, self.node_y - ty) <= reach

    def _goal_edges(self, nodes):
        """Straight edges from `nodes` to the target's circle: unit vector and length."""
        tx, ty = self.target_xy
        dx, dy = tx - self.node_x[nodes], ty - self.node_y[nodes]
        dist = np.hypot(dx, dy)
        safe = np.maximum(dist, 1e-9)
        return dx / safe, dy / safe, np.maximum(dist - self.radius, 1e-6)

    def _bands_whole(self, lab, width) -> int:
        """The search in a steady flow: every edge leaving a pass's nodes is integrated whole (`_integrate`).

        In buckets `width` wide in keys (delta-stepping): every open node whose key is within the
        bucket is expanded at once, and a node an expansion improves within the bucket is opened and
        expanded again, until none is left in it; no node of a later bucket can improve one of an
        earlier (the heuristic is consistent), so the labels are exact, in a fraction of the
        passes of one node at a time (each pass is a few dozen numpy calls, what the search costs here).
        """
        clear = self._lattice_clear()
        lengths, ux, uy = self._lattice_edges()
        near_goal = self._near_goal()
        expanded = 0

        fastest = self._fastest()

        def launch(src, dst, ex, ey, length, heading=None):
            """Edges leaving `src` (`heading`: their lattice heading; None: to the target's circle), integrated
            unless even at the fastest ground speed they could make (`_fastest`) they would not improve `dst`."""
            for k in range(self.sv.size):
                price = float(self.price[k])
                top = self.sv[k] + self.max_flow if heading is None else fastest[heading, k]
                go = np.flatnonzero(lab.g[src] + price * length / top < lab.g[dst])
                if go.size < src.size:
                    self.pruned += src.size - go.size
                s_, d_ = src[go], dst[go]
                x0, y0, t0 = self.node_x[s_], self.node_y[s_], lab.tg[s_]
                arrival, cause = self._integrate(x0, y0, t0, ex[go], ey[go], length[go], float(self.sv[k]))
                self._count_blocked(cause)
                ok = np.flatnonzero(cause == 0)
                lab.relax(d_[ok], lab.g[s_[ok]] + price * (arrival[ok] - t0[ok]), arrival[ok],
                          s_[ok], np.full(ok.size, k, dtype=np.int64), lab.g[s_[ok]])

        n = self.n
        when = np.full(n + 1, -1, dtype=np.int64)     # the bucket each node was last expanded in
        bucket, top = 0, -math.inf
        while True:
            kmin = float(np.min(lab.key[:n]))
            if lab.key[n] <= kmin:
                break          # the goal's label is final (no open node keys below it), or nothing is reachable
            if kmin >= top:    # the next bucket
                bucket, top = bucket + 1, kmin + width
            nodes = lab.take_below(top)
            when[nodes] = bucket
            inside, v = self._neighbours(nodes)
            # a node expanded in this bucket may still be improved by another in it (then it is expanded again)
            live = inside & (~lab.closed[v] | (when[v] == bucket))
            expanded += nodes.size
            walled = live & ~clear[nodes]
            if walled.any():          # they cross an unusable node
                self.blocked[BLOCKED_LAND] += int(np.count_nonzero(walled)) * self.sv.size
                live &= ~walled
            src, kk = np.nonzero(live)
            launch(nodes[src], v[src, kk], ux[kk], uy[kk], lengths[kk], kk)
            last = nodes[near_goal[nodes]]
            if last.size:
                ex, ey, span = self._goal_edges(last)
                ok = self._segment_clear(self.node_x[last], self.node_y[last], ex, ey, span)
                self.blocked[BLOCKED_LAND] += int(np.count_nonzero(~ok)) * self.sv.size
                launch(last[ok], np.full(int(np.count_nonzero(ok)), self.n), ex[ok], ey[ok], span[ok])
        return expanded

    def _bands_lazy(self, lab, width) -> int:
        """The search in a flow that changes: edges integrated lazily in time (`_Pool`, `_substep`).

        In buckets `width` wide in keys, as `_bands_whole`, a sub-step call at a time: each pass steps
        every edge that could still key below the bucket's top (`step`), then expands every open node
        keyed below it, whose edges join the next pass; a node improved within the bucket is expanded
        again, and the bucket is done when no node or edge is left in it. (Expanding only once every
        edge below the top was resolved took 652 sub-step calls on the jet crossing, most of them for a
        few dozen edges; this takes 346.)
        """
        g, tg, closed, n = lab.g, lab.tg, lab.closed, self.n
        flow_max = self.max_flow
        lengths, ux, uy = self._lattice_edges()
        near_goal = self._near_goal()
        pool = _Pool()
        final = closed.copy()        # closed in an earlier bucket: nothing can improve them
        before = np.zeros(n, dtype=bool)   # expanded already
        reach = self._reach()        # how soon an edge under way can arrive (None: at s + the largest current)
        reach_rows = (lambda src, heading, k: 0) if reach is None else reach.rows
        # (no reach: every edge's bound row is its speed's, never read)
        reach_classes = np.zeros((1, len(self.dirs)), dtype=np.int64) if reach is None else reach.classes
        reach_tile = np.zeros(n, dtype=np.int64) if reach is None else reach.tile
        di, dj = (np.ascontiguousarray(self.dirs[:, c], dtype=np.int64) for c in (0, 1))
        reach_table = _NO_TABLE if reach is None else reach.progress.table()
        expanded = 0

        def step(cand, until):
            """The pool's rows `cand` whose arrival key could be below `until` integrated one sub-step call further:
            the rows stepped that are still under way.

            A pending edge arrives no sooner than its time so far + what is left of it at the
            fastest ground speed it can have from then on (`_reach`), and costs at least
            its cost so far + that time's at its price: an edge is stepped while the key of that
            bound is below `until`. Edges that can no longer improve their node (final, or even
            the cheapest finish would not beat its label) are dropped, and so are edges that left a
            label their own node no longer has: it was improved (and is expanded again), and an edge
            leaves a node when it is reached, as the time-dependent Dijkstra it is checked against
            does (tests/gplan/test_astar_exact.py). In a current stronger than the glider a later
            start can arrive sooner: kept, such edges made the search and that Dijkstra disagree
            (a route where it found none, or one sooner than it), and more often once nodes were
            expanded before every edge below the top was resolved. An edge not stepped keeps its
            bound, and `until` only falls within a bucket: it is looked at again in the next one.
            """
            p = pool
            due = kernels.due_rows(cand, until, p.src, p.dst, p.lb, p.kl, p.g0, p.check, p.t, final, g, lab.parent,
                                   lab.pg)
            if not due.size:
                return due
            sub, steps = float(self.settings.substep_s), SUBSTEPS_PER_CALL
            px, py, pt = kernels.midpoints_rows(due, p.x0, p.y0, p.ex, p.ey, p.length, p.d, p.t, p.w, sub, steps)
            u, v, status = self._sample(px, py, pt)
            counts = np.zeros(len(CAUSES) + 1, dtype=np.int64)
            # on, relaxing the edges that finished, bounding the rest: `ended` those finished or blocked that
            # were being checked (a label replaced since is no longer stale: not lost)
            on, ended, late = kernels.step_pool(
                due, u, v, status, px, py, p.f, p.i, self.t_end, sub, steps, self.usable, float(self.cell),
                float(self.i0), float(self.j0), self.nx, self.ny, _OK, _OUT_OF_TIME, BLOCKED_LAND, BLOCKED_CURRENT,
                BLOCKED_SLOW, BLOCKED_HORIZON, counts, g, tg, lab.parent, lab.pk, lab.pg, lab.key, lab.closed,
                lab.touched, flow_max, reach is not None, reach_table, lab.h, lab.clock is not None,
                lab.clock_table, lab.clock_ahead)
            self.beyond_forecast += late
            if counts.any():
                for c in CAUSES:
                    self.blocked[c] += int(counts[c])
            if ended.size:     # checked: where the node's label now gives no better, what came through it is dropped
                lost = ended[lab.stale(p.src[ended], p.dst[ended])]
                if lost.size:
                    on = np.concatenate([on, relaunch(lab.unset(np.unique(p.dst[lost])))])
            return on

        def bound(rows):
            """The pool's `rows`' lower bounds: cost (lb) and key (kl), from the soonest each can arrive."""
            p = pool
            kernels.bounds(rows, p.length, p.d, p.t, p.s, p.off, p.p, p.row, p.dst, p.lb, p.kl, g, flow_max,
                           reach is not None, reach_table, lab.h, lab.clock is not None, lab.clock_table,
                           lab.clock_ahead)

        def launch(src, dst, ex, ey, length, fu, fv, heading=None, again=None):
            """Edges leaving `src` nodes (`heading`: their lattice heading; None: to the target's circle), one per
            speed the glider may choose; `again`: per edge, its node was expanded before (its edges then may
            reach labels its old edges set: `check`)."""
            check = np.zeros(src.size, dtype=np.int64)
            if again is not None and again.any():
                at = np.flatnonzero(again)
                check[at] = lab.stale(src[at], dst[at])
            for k in range(self.sv.size):
                row = reach_rows(src, heading, k)
                first = pool.grow(src.size)
                kernels.fill_pool(pool.f, pool.i, first, src, dst, self.node_x, self.node_y, ex, ey, length, tg, g,
                                  fu, fv, float(self.sv[k]), float(self.price[k]), k,
                                  np.broadcast_to(np.asarray(row, dtype=np.int64), src.shape), check, SLOW_EDGE_FACTOR)
                bound(np.arange(first, pool.size))

        def relaunch(nodes):
            """Edges into `nodes` (labels just dropped) from every node expanded with the label it has: the pool's
            new rows."""
            first = pool.size
            grid = nodes[nodes < n]
            if grid.size:
                inside, w = self._neighbours(grid, into=True)
                at, kk = np.nonzero(inside & closed[w] & np.isfinite(g[w]))
                src = w[at, kk]
                fu, fv, _ = self.flow.sample(self.node_x[src], self.node_y[src], tg[src])
                launch(src, grid[at], ux[kk], uy[kk], lengths[kk], fu, fv, kk)
            if nodes[-1] == n:      # the goal: from every expanded node within reach of it
                src = np.flatnonzero(near_goal & closed[:n] & np.isfinite(g[:n]))
                if src.size:
                    ex, ey, span = self._goal_edges(src)
                    fu, fv, _ = self.flow.sample(self.node_x[src], self.node_y[src], tg[src])
                    launch(src, np.full(src.size, n), ex, ey, span, fu, fv)
            return np.arange(first, pool.size)

        top = -math.inf
        cand = np.zeros(0, dtype=np.int64)   # pool rows to look at: stepped and still under way, or just launched
        while True:
            if cand.size:
                cand = step(cand, min(top, float(lab.key[n])))
            kmin = float(np.min(lab.key[:n]))
            if not cand.size:            # no edge left that could key below the bucket's top or the goal's label
                if lab.key[n] <= min(kmin, top):
                    break                # the goal's label is final: no node or edge can key below it
                if kmin >= top:          # the bucket is done: every label keyed below its top is final
                    final[:] = closed
                    pool.compact()
                    if not math.isfinite(kmin):     # nothing open: pending edges may still arrive
                        rows = np.flatnonzero(np.isfinite(pool.t))
                        while rows.size:
                            rows = step(rows, float(lab.key[n]))
                        kmin = float(np.min(lab.key[:n]))
                        if not math.isfinite(kmin):
                            break        # the goal's label (if any) is final
                    top = kmin + width
                    cand = np.flatnonzero(np.isfinite(pool.t))   # every edge against the new top
                    continue
            if kmin >= top:
                continue                 # no node to expand: edges still to step
            nodes = lab.take_below(top)
            expanded += nodes.size
            again = before[nodes]        # expanded before, since improved
            before[nodes] = True
            # each edge's first ground-speed guess (where its first sub-steps' midpoints are placed):
            # the closed form with the flow at its node as it leaves
            fu, fv, _ = self._sample(self.node_x[nodes], self.node_y[nodes], tg[nodes])
            first = pool.grow(nodes.size * len(self.dirs) * self.sv.size)     # at most
            pool.shrink(first + kernels.launch_lattice(
                pool.f, pool.i, first, nodes, fu, fv, again, final, self.nx, self.ny, di, dj, ux, uy, lengths,
                self.node_x, self.node_y, tg, g, lab.parent, lab.pg, reach_classes, reach_tile, self.sv,
                self.price, SLOW_EDGE_FACTOR))
            bound(np.arange(first, pool.size))
            near = near_goal[nodes]
            if near.any():
                ex, ey, span = self._goal_edges(nodes[near])
                launch(nodes[near], np.full(int(np.count_nonzero(near)), n), ex, ey, span, fu[near], fv[near],
                       again=again[near])
            cand = np.concatenate([cand, np.arange(first, pool.size)])
        return expanded

    def _count_blocked(self, cause):
        if cause.any():
            counts = np.bincount(cause, minlength=len(CAUSES) + 1)
            for c in CAUSES:
                self.blocked[c] += int(counts[c])

    def _speeds_note(self) -> str:
        if self.speeds.size == 1 or self.settings.objective == "energy":
            return ""     # _energy_search says how it chose
        return f", {self.settings.objective}-optimal over speeds {', '.join(f'{v:g}' for v in self.speeds)} m/s"

    def _smooth(self, xs, ys, ts, ks):
        """Any-angle shortcuts: from each kept point, straight to the farthest of the next points it reaches cheaper.

        The grid route zigzags between its headings (up to 1/cos(half the widest gap) longer);
        a straight edge, integrated through time like any other, replaces a run of grid edges
        whenever, at one of the speeds the glider may choose, it costs no more than the grid
        route does (arrives no later, for the time objective). Every shortcut from every
        point is integrated in one batch per speed from the grid route's times; the kept
        points are then integrated once more in order from the start, so every time is the
        one flying the kept route gives, and a shortcut that spoils what comes after it is
        given up (`_fly_in_order`). The last leg still ends on the target's circle.
        """
        path = self._shortcuts(xs, ys, ts, ks)
        kept = np.array([leg[0] for leg in path])
        xs, ys, path = xs[kept], ys[kept], [(m, *leg[1:]) for m, leg in enumerate(path)]    # the kept points only
        if any(leg[4] for leg in path):
            # once more over the kept points, any of them to any later one (the grid's ties put the
            # bends anywhere along a run, so a run's own points need not lie on its straight line).
            # With none taken they are the same shortcuts, from times differing by the two integrations'
            # difference: not looked at again (on the jet crossing they joined five pairs of legs, under 1 s
            # sooner, and 0.05 s of its 0.41 s search; in 150 random changing flows 13 routes differ, the
            # latest by 5.8 s in 38 h, one with 20 points where it had 9)
            path = self._shortcuts(xs, ys, np.array([leg[1] for leg in path]),
                                   np.array([leg[3] for leg in path[1:]], dtype=np.int64), path)
        self.unflown = _unflyable(path)
        return [(float(xs[p]), float(ys[p]), t) for p, t, *_ in path], [leg[3] for leg in path[1:]]

    def _shortcuts(self, xs, ys, ts, ks, own=None):
        """The route through (xs, ys) at times ts (legs at speeds ks) with every shortcut it can take, flown in
        order (`_fly_in_order`'s path). `own`: these legs already flown in order (ts their times); None: ts are
        the search's labels."""
        n = len(xs)
        cs = np.concatenate([[0.0], np.cumsum(self.price[ks] * np.diff(ts))])   # the grid route's cost so far
        if n < 3:
            return own if own is not None else \
                [(m, float(ts[m]), float(cs[m]), int(ks[m - 1]) if m else -1, False, False) for m in range(n)]
        ii, kk = np.meshgrid(np.arange(n - 1), np.arange(2, SMOOTH_LOOKAHEAD + 1), indexing="ij")
        jj = ii + kk
        ok = jj < n
        ii, jj = ii[ok], jj[ok]
        budget = cs[jj] - cs[ii]
        best = np.full(ii.size, np.inf)
        best_k = np.zeros(ii.size, dtype=np.int64)
        for k in range(self.sv.size):
            price = float(self.price[k])
            deadline = ts[ii] + budget / price + 1e-6
            arrival = np.full(ii.size, np.inf)
            go = np.arange(ii.size)
            if not self.steady:     # first the search's way: those it finds later by more than the two integrations
                # differ are not flown finely (one it finds blocked may be crossed finely: at the edge of what the
                # glider can cross, the two disagree)
                _, why = self._segments(xs, ys, ii, jj, ts[ii], k, ts[ii] + budget * (1.0 + SCREEN_SLACK) / price,
                                        coarse=True)
                go = np.flatnonzero(why != BLOCKED_SLOW)
            arrival[go] = self._segments(xs, ys, ii[go], jj[go], ts[ii[go]], k, deadline=deadline[go])[0]
            cost = price * (arrival - ts[ii])
            take = cost < best
            best[take], best_k[take] = cost[take], k
        slack = 1e-6 * float(np.max(self.price))
        cheaper = best <= budget + slack
        if not cheaper.any() and own is not None:
            return own
        hop = np.full((n, SMOOTH_LOOKAHEAD + 1), -1, dtype=np.int64)    # the speed of each shortcut taken, -1: none
        hop[ii[cheaper], (jj - ii)[cheaper]] = best_k[cheaper]
        # later than the labels by the two integrations' difference is not a shortcut's doing (`LATE_SLACK`)
        most = cs[-1] * (1.0 + LATE_SLACK) if own is None else cs[-1]
        return self._fly_in_order(xs, ys, ts, ks, hop, most + slack, own)

    def _fly_in_order(self, xs, ys, ts, ks, hop=None, most=math.inf, own=None):
        """The route with the shortcuts `hop` allows (the farthest from each point; None: none), flown in order
        from the start: per point (index, time, cost so far, the speed of the leg into it, whether that leg is a
        shortcut, whether it could not be flown), every time the one flying it gives.

        Where a later start can arrive sooner (a current stronger than the glider) a shortcut that
        arrives sooner than the route does can leave the glider where the route's next leg cannot
        be flown then, or at the end later than the route's own legs flown in order (`own`, flown
        when needed: the flight costs more than `most`): then the last shortcut before is not taken
        and the route is flown again from where it left. A leg of the route's own that cannot be
        flown from when the glider gets there with no shortcut before it (the route is flown more
        finely than the search's edges: UNFLOWN) keeps the route's time; a flight with fewer such
        legs than its own is kept whatever its time.
        """
        n = len(xs)
        mine = hop is None
        hop = np.full((n, 1), -1, dtype=np.int64) if mine else hop
        path = [(0, float(ts[0]), 0.0, -1, False, False)]
        backs = 0
        while True:
            i, t, cost = path[-1][:3]
            if i == n - 1:
                if mine or cost <= most:
                    return path
                if own is None:
                    own = self._fly_in_order(xs, ys, ts, ks)
                if (_unflyable(path), cost) <= (_unflyable(own), own[-1][2]):
                    return path          # fewer legs it cannot fly than its own legs, or as few and no later
                if backs < MAX_BACKTRACKS and self._undo_shortcut(path, hop):
                    backs += 1
                    continue
                return own
            hops = np.flatnonzero(hop[i] >= 0)
            b, k = (i + int(hops[-1]), int(hop[i, hops[-1]])) if hops.size else (i + 1, int(ks[i]))
            arr, _ = self._segments(xs, ys, np.array([i]), np.array([b]), np.array([t]), k)
            price = float(self.price[k])
            if math.isfinite(arr[0]):
                path.append((b, float(arr[0]), cost + price * (float(arr[0]) - t), k, b > i + 1, False))
            elif b > i + 1:
                hop[i, b - i] = -1     # this shortcut, flown from when the glider gets there, is blocked
            else:
                # the route's own leg, blocked from when the glider gets there: only from when a shortcut
                # brought it (then not that shortcut), or from the route's own time too (UNFLOWN: its time)
                spoiled = t != float(ts[i]) and math.isfinite(
                    self._segments(xs, ys, np.array([i]), np.array([b]), np.array([float(ts[i])]), k)[0][0])
                if spoiled and backs >= MAX_BACKTRACKS:
                    return own if own is not None else self._fly_in_order(xs, ys, ts, ks)
                if spoiled and self._undo_shortcut(path, hop):
                    backs += 1
                else:
                    path.append((b, float(ts[b]), cost + price * max(float(ts[b]) - t, 0.0), k, False, True))

    @staticmethod
    def _undo_shortcut(path, hop) -> bool:
        """The last shortcut flown on `path` not taken again: the path cut back to where it left (False: none)."""
        for m in range(len(path) - 1, 0, -1):
            if path[m][4]:
                hop[path[m - 1][0], path[m][0] - path[m - 1][0]] = -1
                del path[m:]
                return True
        return False

    def _segments(self, xs, ys, ii, jj, t0, k, deadline=None, coarse=False):
        """Edges from route point ii to jj leaving at t0 at speed k (the last point: on the target's circle)."""
        dx, dy = xs[jj] - xs[ii], ys[jj] - ys[ii]
        dist = np.hypot(dx, dy)
        span = np.where(jj == len(xs) - 1, dist - self.radius, dist)
        safe = np.maximum(dist, 1e-9)
        return self.cross(xs[ii], ys[ii], t0, dx / safe, dy / safe, np.maximum(span, 1e-6), self.sv[k],
                          deadline=deadline, coarse=coarse)

    def _infeasible(self, reached_s, expanded) -> Route:
        tx, ty = self.target_xy
        reached = np.isfinite(reached_s)
        dist = np.where(reached, np.hypot(self.node_x - tx, self.node_y - ty), np.inf)
        best = int(np.argmin(dist))
        lat, lon = self.frame.to_latlon(self.node_x[best], self.node_y[best])
        blocked = "; ".join(f"{count} edges blocked by {CAUSES[c]}" for c, count in self.blocked.items() if count)
        days = self.settings.horizon_days
        reason = (f"no path to within {self.radius:g} m of the target in {days:g} days: the reachable set ends "
                  f"{dist[best] / 1000:.1f} km from the target (closest at {float(lat):.4f}, {float(lon):.4f}, "
                  f"reached after {(reached_s[best] - self.t0) / 3600:.1f} h)" + (f"; {blocked}" if blocked else ""))
        return self._route(False, reason, [], [], None, expanded)

    def _route(self, feasible, reason, pts_xy, legs, arrival, expanded) -> Route:
        if self.beyond_forecast:
            reason += "; " + BEYOND_FORECAST
        points = []
        for x, y, t in pts_xy:
            lat, lon = self.frame.to_latlon(x, y)
            points.append((float(lat), float(lon), float(t)))
        energy = None
        if feasible:
            dts = np.diff([p[2] for p in pts_xy]) if len(pts_xy) > 1 else np.zeros(0)
            energy = float(np.sum(self.power[np.asarray(legs, dtype=np.int64)] * dts))
        return Route(feasible=feasible, reason=reason, points=tuple(points), arrival_s=arrival,
                     start_time_s=self.t0, compute_s=time.perf_counter() - self.t_clock, expanded=expanded,
                     cells=(self.nx, self.ny), cell_m=self.cell, headings=len(self.dirs),
                     max_flow_mps=self.max_flow, blocked={CAUSES[c]: n for c, n in self.blocked.items() if n},
                     objective=self.settings.objective, energy_j=energy,
                     leg_speeds_mps=tuple(float(self.speeds[k]) for k in legs))


class _Labels:
    """The search's labels, one per node and one for the goal (node n): cost (s or J), the time it is reached
    (POSIX s, carried with the cost), parent, the speed (index) of the edge into it, the cost of the parent's
    label that edge left (pg), key g + h, closed."""

    def __init__(self, n, usable, h, clock=None):
        self.clock = clock      # a `_Clock` (then h is the larger of the two bounds) or None
        self.g = np.full(n + 1, np.inf)
        self.tg = np.full(n + 1, np.inf)
        self.parent = np.full(n + 1, -1, dtype=np.int64)
        self.pk = np.zeros(n + 1, dtype=np.int64)
        self.pg = np.full(n + 1, np.nan)
        self.key = np.full(n + 1, np.inf)
        self.closed = np.append(~usable, False)
        self.h = h
        # as the kernels take the clock (none: a table never read), and their scratch (a flag per node, all False
        # between calls)
        self.clock_table = _NO_TABLE if clock is None else clock.progress.table()
        self.clock_ahead = np.zeros(1) if clock is None else clock.ahead
        self.touched = np.zeros(n + 1, dtype=np.bool_)

    def take_below(self, top):
        """The open nodes (not the goal) keyed below `top`, taken off the open set to be expanded."""
        nodes = np.flatnonzero(self.key[:-1] < top)
        self.key[nodes] = np.inf
        self.closed[nodes] = True
        return nodes

    def stale(self, src, dst):
        """Whether each label at `dst` came over an edge from `src` that left a label `src` no longer has."""
        return kernels.stale(src, dst, self.parent, self.pg, self.g)

    def unset(self, nodes):
        """The labels at `nodes` and every label reached through them dropped: the nodes dropped, all unreached."""
        dropped = []
        while nodes.size:
            dropped.append(nodes)
            self.g[nodes] = self.tg[nodes] = self.key[nodes] = np.inf
            self.pg[nodes] = np.nan
            self.closed[nodes] = False
            children = np.flatnonzero(np.isin(self.parent, nodes))
            self.parent[nodes] = -1
            nodes = children
        return np.unique(np.concatenate(dropped))

    def key_of(self, nodes, cost, t):
        """g + h of labels at `nodes` for `cost`, reached at times t (a lower bound if both are)."""
        return kernels.keys(nodes, cost, t, self.h, self.clock is not None, self.clock_table, self.clock_ahead)

    def relax(self, dst, cost, arrival, src, k, g0):
        """Edges src -> dst that left labels costing g0, arriving at `arrival` for `cost` (speed k): the cheapest
        into each node, if better (kernels.relax); a node improved is open again, if it was expanded (a node
        improved within its bucket)."""
        kernels.relax(dst, cost, arrival, src, k, g0, self.g, self.tg, self.parent, self.pk, self.pg, self.key,
                      self.closed, self.touched, self.h, self.clock is not None, self.clock_table, self.clock_ahead)


class _Progress:
    """The most an edge or a route can make good along its direction from the scan's first time to every time,
    per row (`_Search._clock`, `_reach`): piecewise linear and increasing, at each interval's rate, and after the
    scan's last time at `tail` (m/s, per row) for `span_m` more."""

    def __init__(self, times, rate, tail, span_m):
        rows = rate.shape[0]
        rel = times - times[0]
        made = np.concatenate([np.zeros((rows, 1)), np.cumsum(rate * np.diff(times)[None, :], axis=1)], axis=1)
        at = np.concatenate([np.repeat(rel[None, :], rows, axis=0), (rel[-1] + span_m / tail)[:, None]], axis=1)
        made = np.concatenate([made, made[:, -1:] + span_m], axis=1)
        self.t0, self.dt = float(times[0]), float(times[1] - times[0])
        self.at, self.made = np.ascontiguousarray(at), np.ascontiguousarray(made)
        # where to start looking up a distance made good: per row, the interval at every 1/PROGRESS_INDEX of it
        # (every row in one search, each offset past the one before)
        self.per_m = PROGRESS_INDEX / made[:, -1]
        marks = np.arange(PROGRESS_INDEX)[None, :] / self.per_m[:, None]
        span = float(made.max()) + 1.0
        offset = (np.arange(rows) * span)[:, None]
        found = np.searchsorted((made + offset).ravel(), (marks + offset).ravel(), side="right") - 1
        self.index = (found.reshape(rows, -1) - np.arange(rows)[:, None] * made.shape[1]).clip(0, made.shape[1] - 2)

    def soonest(self, row, t, distance):
        """The soonest edges or routes of `row`s can have made good `distance` along their direction from time t."""
        return kernels.soonest(self.table(), row, t, distance)

    def table(self):
        """The tables as the kernels take them."""
        return self.at, self.made, self.t0, self.dt, self.index, self.per_m


class _Reach:
    """`_Search._reach`: a `_Progress` row per bound class and speed (class x speeds + k), then one per speed for
    edges to the target's circle; the class of an edge is `classes[tile of its node, its lattice heading]` (one
    tile, a class per heading, unless `_Search._tiled_reach`)."""

    def __init__(self, progress, classes, tile, count, speeds):
        self.progress, self.classes, self.tile, self.count, self.speeds = progress, classes, tile, count, speeds

    def rows(self, src, heading, k):
        """The rows of edges from nodes `src` along lattice `heading` (None: to the target's circle) at speed k."""
        if heading is None:
            return self.count * self.speeds + k
        return self.classes[self.tile[src], heading] * self.speeds + k

    def soonest(self, rows, t, distance):
        return self.progress.soonest(rows, t, distance)


class _Clock:
    """The earliest a node's label can reach the target's circle, knowing when it is reached (`_Search._clock`):
    the distance each node must make good along the start-to-target line, and the most it can make good there
    (`_Progress`, one row)."""

    def __init__(self, progress, ahead):
        self.progress, self.ahead = progress, ahead


class _Pool:
    """Edges being integrated: each advances only as far as the search needs its arrival (t = inf: ended).

    Per edge: its (duty) speed s, its price p (cost per second: 1 for time, W for energy)
    and off, so that its cost on arriving at time t is off + p t; its `_Search._reach` row;
    the lower bounds on its cost (lb) and key (kl), which move only when it is stepped; the cost of the label it
    left (g0: an edge whose node has a better label since is dropped); and `check`: its node's label improved
    since an edge from it reached dst, which must be flown to its end (`_Search._bands_lazy`). Kept in buffers that
    double when full (a pass adds hundreds of edges to tens of thousands), the views the
    first `size` of them.
    """

    FLOATS = ("x0", "y0", "ex", "ey", "length", "d", "t", "w", "limit", "s", "p", "off", "lb", "kl", "g0")

    def __init__(self):
        self.f = np.zeros((len(self.FLOATS), 1024))
        self.i = np.zeros((5, 1024), dtype=np.int64)
        self.size = 0
        self._views()

    def _views(self):
        f, i, n = self.f, self.i, self.size
        for k, name in enumerate(self.FLOATS):
            setattr(self, name, f[k, :n])
        self.src, self.dst, self.k, self.row, self.check = i[0, :n], i[1, :n], i[2, :n], i[3, :n], i[4, :n]

    def grow(self, m) -> int:
        """Room for m more rows, which kernels.fill_pool fills: the first of them."""
        a, b = self.size, self.size + m
        if b > self.f.shape[1]:
            cap = max(2 * self.f.shape[1], b)
            self.f = np.concatenate([self.f[:, :a], np.zeros((self.f.shape[0], cap - a))], axis=1)
            self.i = np.concatenate([self.i[:, :a], np.zeros((self.i.shape[0], cap - a), dtype=np.int64)], axis=1)
        self.size = b
        self._views()
        return a

    def shrink(self, size):
        """The rows from `size` on (grown but not filled) given back."""
        self.size = size
        self._views()

    def compact(self):
        live = int(np.count_nonzero(np.isfinite(self.t)))
        if live < 0.7 * self.size:
            self.size = kernels.compacted(self.f, self.i, self.size, self.FLOATS.index("t"))
            self._views()


def _unflyable(path) -> int:
    """How many legs of a `_Search._fly_in_order` path cannot be flown from when the glider gets there (UNFLOWN)."""
    return sum(1 for leg in path if leg[5])


def _between_octants(octants, ex, ey) -> np.ndarray:
    """(time, direction) the largest current component along each unit (ex, ey), bounded from the largest along
    the eight octant directions (`octants`, (time, 8): east, then every 45 degrees counter-clockwise): a
    direction between two of them is a sum a d1 + b d2 of theirs with a, b >= 0, and a component along it is
    at most a x d1's + b x d2's."""
    angle = np.arctan2(ey, ex) % math.tau
    j = np.minimum((angle // (math.pi / 4)).astype(np.int64), 7)
    lo = j * (math.pi / 4)
    a = np.sin(lo + math.pi / 4 - angle) / math.sin(math.pi / 4)
    b = np.sin(angle - lo) / math.sin(math.pi / 4)
    return a[None, :] * octants[:, j] + b[None, :] * octants[:, (j + 1) % 8]


def _poly_xy(frame: LocalFrame, polygon) -> np.ndarray:
    pts = np.array(polygon, dtype=float)
    x, y = frame.to_xy(pts[:, 0], pts[:, 1])
    return np.column_stack([x, y])
