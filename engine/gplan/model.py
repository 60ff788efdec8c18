"""The planner's records: the glider as the planner models it, the mission, and the plan it makes."""
from __future__ import annotations

import math
from dataclasses import dataclass

from engine.schema import field_defaults
from engine.settings.bounds import FASTEST_SPEED_MPS, SLOWEST_SPEED_MPS  # noqa: F401 (the planner's speeds)
from engine.settings.planner import DEFAULT_PLANNER, PLANNERS
from engine.settings.vehicle import VehicleSettings

_V = field_defaults(VehicleSettings)   # the vehicle's defaults, written once on the section

MISSION_KINDS = ("virtual_mooring", "line_control")


@dataclass(frozen=True)
class GliderModel:
    speed_mps: float = _V["speed_mps"]                              # through-water horizontal speed
    surfacing_interval_s: float = _V["surfacing_interval_h"] * 3600.0  # underwater time between surfacings
    surface_time_s: float = _V["surface_time_min"] * 60.0            # time at the surface (drifting with the flow)
    waypoint_radius_m: float = _V["waypoint_radius_m"]              # goto_list list_when_wpt_dist
    current_correction: bool = _V["current_correction"]             # aims off by its own depth-averaged current
    heading_bias_deg: float = 0.0          # it flies this far clockwise of the heading it steers (learned)
    track_uncertainty_m: float = 0.0       # how far its fixes land from the predictions lately (learned: p90)
    # a dive that runs past its expected time flies on at this fraction of its speed (learned): 1, more yos at
    # the same speed; 0, the same yos sunk more slowly, no further through the water (sunfish's pump)
    overrun_speed_fraction: float = 1.0

    def __post_init__(self):
        for name in ("speed_mps", "surfacing_interval_s", "waypoint_radius_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"glider {name} must be a positive number, got {value!r}")
        if not (math.isfinite(self.surface_time_s) and self.surface_time_s >= 0):
            raise ValueError(f"glider surface_time_s must be >= 0, got {self.surface_time_s!r}")
        if not 0.0 <= self.overrun_speed_fraction <= 1.0:
            raise ValueError(f"glider overrun_speed_fraction must be within 0..1, got {self.overrun_speed_fraction!r}")

    @property
    def longest_dive_s(self) -> float:
        """A fix further than this after the one before it: surfacings were missed, the dive's path is unknown."""
        return 2 * (self.surfacing_interval_s + self.surface_time_s)


@dataclass(frozen=True)
class Mission:
    """Virtual mooring: hold station at one target (the planner's target_index, usually 0).
    Line control: visit the targets in turn, looping.

    Line control goes to the next target once within `radius_m` of the active one,
    after the last back to the first: two targets shuttle A->B->A; for a
    back-and-forth over more, list the way back too (A, B, C, B).
    """

    kind: str
    targets: tuple[tuple[float, float], ...]  # (lat, lon)
    radius_m: float = 500.0
    planner: str = DEFAULT_PLANNER   # naive | track | astar (engine.settings.planner says what each does)
    astar: object = None       # engine.gplan.astar.AstarSettings (None: its defaults)

    def __post_init__(self):
        object.__setattr__(self, "targets", tuple((float(lat), float(lon)) for lat, lon in self.targets))
        if self.kind not in MISSION_KINDS:
            raise ValueError(f"mission kind must be one of {', '.join(MISSION_KINDS)}, not {self.kind!r}")
        if not self.targets:
            raise ValueError("a mission needs at least one target")
        if self.kind == "line_control" and len(self.targets) < 2:
            raise ValueError("line control needs at least two targets")
        if self.planner not in PLANNERS:
            raise ValueError(f"mission planner must be one of {', '.join(PLANNERS)}, not {self.planner!r}")
        if not self.radius_m > 0:
            raise ValueError(f"mission radius_m must be positive, got {self.radius_m!r}")

    def next_index(self, index: int) -> int:
        return index if self.kind == "virtual_mooring" else (index + 1) % len(self.targets)


@dataclass(frozen=True)
class Leg:
    """One dive: from the dive position to the predicted surfacing."""

    start_time_s: float
    end_time_s: float
    start: tuple[float, float]     # predicted (lat, lon) where the glider dives
    end: tuple[float, float]       # predicted (lat, lon) where it surfaces
    heading_deg: float             # through-water heading flown (mean over the leg)
    waypoint: tuple[float, float]  # the waypoint that makes the glider fly that heading
    target_index: int              # the target this leg works toward
    feasible: bool
    note: str = ""                 # e.g. "cross-flow 0.42 m/s beats the glider (0.30): heading saturated"


@dataclass(frozen=True)
class Plan:
    planner: str                                     # what made it: "naive" | "track" | "astar"
    waypoints: tuple[tuple[float, float], ...]       # 1..8, for the goto file, in order
    num_legs_to_run: int                             # for the goto file: -1 loop the list, -2 fly it once
    legs: tuple[Leg, ...]
    predicted_surfacing: tuple[float, float, float]  # (lat, lon, time_s) of the NEXT surfacing
    target_index: int                                # active target at the next surfacing
    warnings: tuple[str, ...]
    route: object = None                             # engine.gplan.astar.Route the legs track (planner astar)
    arrival_s: float | None = None                   # when the glider model flying the plan reaches the target
                                                     # (its active one at the fix; within the horizon, else None)
    choice: object = None                            # engine.gplan.choice.Choice: route or baseline, and why
