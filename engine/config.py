"""The GENIoS configuration file: what the engine does for each glider.

The pydantic models below are the schema of the engine's keys (each documented at its
field; config/README.md's key table is generated from them by `genios config keys`).
`load_config()` reads a file through the one loader (engine.schema), so relative paths
are taken from the file's folder (a config works wherever it is started from: a
systemd unit, a pilot's shell, CI), and a file with any problem refuses to load with
every problem listed, one line each, naming the file, the line and the setting:

    config/x.yaml:14: gliders[0].mission.radius_m: must be > 0, got -5

The models build the runtime objects the engine uses (`GeniosConfig`, `GliderConfig`,
`Mission`, `GliderModel`, `SafetyRules`, `SimConfig`); nothing else reads YAML.
Adding a key: a field with `Field(default, bounds, description=...)` on its model,
used in that model's `build()`, then `python -m engine.config_docs --write`.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath
from typing import Annotated, Any, Literal, Mapping, get_args

from pydantic import Field, field_validator, model_validator

from engine.dockserver.ssh import SshConfig
from engine.alerts.settings import AlertSettings
from engine.errors import ConfigError
from engine.flow.base import MAX_CURRENT_MPS
from engine.flow.spec import FlowSpec
from engine.gplan.model import FASTEST_SPEED_MPS, SLOWEST_SPEED_MPS
from engine.gplan.rules import CLEARANCE_M
from engine.gsim.config import SimulationSettings
from engine.schema import (
    ConfigPath, Flag, NotEmpty, GliderName, Number, Polygon, Position, SchemaModel, Text, Whole, check, cross_checks,
    problem, problems, read_yaml, tagged_union, unique_names,
)

Mode = Literal["manual", "autonomous", "dry_run"]
Controller = Literal["genios", "naive"]
MODES = get_args(Mode)
CONTROLLERS = get_args(Controller)
DEFAULT_FLOW = {"type": "uniform", "u_mps": 0.0, "v_mps": 0.0}


# ---------------------------------------------------------------------------- runtime objects


@dataclass(frozen=True)
class DockserverConfig:
    """Where the glider's dockserver folders are: `<path>/<glider>/logs`, `to-glider`, ...

    `path` is on this machine, or on the dockserver (a PurePosixPath) when `ssh` says how to reach it.
    """

    path: Path
    ssh: SshConfig | None = None


@dataclass(frozen=True)
class GliderConfig:
    name: str
    dockserver: DockserverConfig
    mission: Any            # engine.gplan.model.Mission
    flow_spec: dict         # the engine's forecast flow, as written (for the journal and the TUI)
    flow: Any               # engine.flow.base.FlowField built from flow_spec
    mode: str               # the mode a new journal starts with; the journal's mode wins after that
    controller: str
    glider: Any             # engine.gplan.model.GliderModel: the engine's model of the vehicle
    safety: Any             # engine.checks.safety.SafetyRules
    coast_angle_deg: float | None = None  # along-shore bearing for flow figures (None: east/north)
    flow_warning_mps: float = 0.3         # the flow comparison flags a dive when glider and prediction exceed it
    trust: Any = None       # engine.checks.forecast_trust.TrustRules: when the forecast is not trusted (None: defaults)


@dataclass(frozen=True)
class GeniosConfig:
    path: Path
    state_dir: Path
    poll_interval_s: float
    horizon_h: float
    gliders: tuple[GliderConfig, ...]
    simulation: Any = None  # engine.gsim.config.SimConfig, when the file has a `simulation:` section
    alerts: Any = None      # engine.alerts.settings.AlertConfig: who is called, and for what
    raw: dict = field(default_factory=dict, repr=False, compare=False)
    report: Any = None      # ReportConfig: figures refreshed by the running engine (None: off)

    def glider(self, name: str | None) -> GliderConfig:
        """The named glider, or the only one; a one-line error otherwise."""
        if name is None:
            if len(self.gliders) == 1:
                return self.gliders[0]
            names = ", ".join(g.name for g in self.gliders)
            raise ConfigError(f"{self.path}: several gliders ({names}): say which with --glider NAME")
        for g in self.gliders:
            if g.name == name:
                return g
        names = ", ".join(g.name for g in self.gliders)
        raise ConfigError(f"{self.path}: no glider named {name!r} (configured: {names})")

    @property
    def journal_path(self) -> Path:
        return self.state_dir / "journal.sqlite"


# ---------------------------------------------------------------------------- the schema


class SshSettings(SchemaModel):
    """The dockserver is another machine: reach it over SSH and SFTP (see README, "The dockserver over SSH")."""

    host: Text = Field(description="the dockserver's host name or address")
    port: Whole = Field(22, ge=1, le=65535, description="its SSH port")
    user: Text = Field(description="the account GENIoS logs in as; it must be able to write `<path>/<name>/to-glider` "
                                   "and create `.genios-staging` beside it")
    key_file: ConfigPath = Field(description="the private key GENIoS logs in with, without a passphrase (the engine "
                                             "runs unattended); no agent and no other key is tried")
    known_hosts: ConfigPath = Field(description="the dockserver's pinned host key, an OpenSSH known_hosts file "
                                                "(`ssh-keyscan -p PORT HOST`, fingerprint checked with the "
                                                "dockserver's administrator); an unknown or changed key is refused")
    timeout_s: Number = Field(15.0, ge=1, le=120, description="the longest any dockserver operation (connect, list, "
                                                              "read, upload) may take before the connection is "
                                                              "dropped and rebuilt; also each network wait's timeout")
    reconnect_max_s: Number = Field(10.0, ge=1, le=3600, description="after failures, reconnecting waits 1 s, 2 s, "
                                                                     "4 s ... (jittered) up to this long; at most "
                                                                     "poll_interval_s, a dockserver that comes back is "
                                                                     "flown again within two polls")

    def build(self) -> SshConfig:
        return SshConfig(host=self.host, port=self.port, user=self.user, key_file=self.key_file,
                         known_hosts=self.known_hosts, timeout_s=self.timeout_s, reconnect_max_s=self.reconnect_max_s)


def _remote_path_absolute(data: Mapping) -> list:
    """Over SSH the path is on the dockserver: relative (or ~) would be taken from this machine."""
    path = data.get("path")
    if data.get("ssh") is not None and isinstance(path, str) and not path.startswith("/"):
        return [(("path",), f"{path!r} must be an absolute path on the dockserver when ssh is set "
                            "(e.g. /var/opt/sfmc-dockserver/stations/default/gliders)")]
    return []


class DockserverSettings(SchemaModel):
    """Where the dockserver keeps the glider's folders."""

    path: ConfigPath = Field(description="the folder holding `<name>/logs`, `<name>/to-glider`, "
                                         "`<name>/archive`: on this machine, or on the dockserver (absolute) when "
                                         "`ssh` is set")
    ssh: SshSettings | None = Field(None, description="how to reach the dockserver over SSH/SFTP; without it, "
                                                      "`path` is a folder on this machine")

    @model_validator(mode="wrap")
    @classmethod
    def _remote_path(cls, data, handler):
        return cross_checks(data, handler, _remote_path_absolute)

    def build(self) -> DockserverConfig:
        if self.ssh is None:
            return DockserverConfig(self.path)
        return DockserverConfig(PurePosixPath(str(self.path)), self.ssh.build())


_RADIUS = dict(gt=0, le=50_000, description="the glider is on station (at a target) within this range (m)")
Planner = Literal["track", "astar"]
_PLANNER = dict(description="track: flow-cancelling path tracking toward the target; astar: plan a time-optimal "
                            "route through the whole forecast (settings in astar:) at each surfacing and track it")


class AstarFields(SchemaModel):
    """The route planner's grid and horizon (engine/gplan/astar.py)."""

    cells: Whole = Field(200, ge=4, le=2000, description="grid cells along the longer side of the planning domain "
                                                          "(the operating area's bounding box, else start and target "
                                                          "padded by margin_km)")
    neighbourhood: Whole = Field(3, ge=1, le=6, description="edges hop up to this many cells: 1 -> 8, 2 -> 16, "
                                                             "3 -> 32, 4 -> 48 headings (a current stronger than the "
                                                             "glider needs 32 or more)")
    objective: Literal["time", "energy"] = Field(
        "time", description="what the route minimises: time to the target's radius, or the glider's energy "
                            "(joules, engine/glider/energy.py: hotel load + propulsion growing with speed cubed; "
                            "at one speed that is the time route)")
    speeds_mps: list[Number] | None = Field(
        None, min_length=1, max_length=6,
        description="through-water speeds the route may choose per leg (m/s; default: the glider's speed). Only "
                    "for genios route: a Slocum goto file cannot command a speed (the mission's yo and pitch set "
                    "it), so with planner: astar the engine plans at the glider's speed_mps and refuses any other")
    horizon_days: Number = Field(14.0, gt=0, le=60, description="the route must arrive within this (days)")
    margin_km: Number = Field(50.0, ge=0, le=2000, description="padding around start and target when there is no "
                                                               "operating area (km)")
    refine: Whole = Field(3, ge=1, le=8, description="search the route found again on a grid this many times finer, "
                                                      "within 4 cells of it (1: off)")

    @field_validator("speeds_mps")
    @classmethod
    def _speeds(cls, v):
        if v is not None:
            for i, speed in enumerate(v):
                if not SLOWEST_SPEED_MPS <= speed <= FASTEST_SPEED_MPS:
                    raise problem(f"{speed:g} m/s is not in [{SLOWEST_SPEED_MPS:g}, {FASTEST_SPEED_MPS:g}]",
                                  at=(i,))
        return v

    def build(self):
        from engine.gplan.astar import AstarSettings

        return AstarSettings(cells=self.cells, neighbourhood=self.neighbourhood, objective=self.objective,
                             horizon_days=self.horizon_days, margin_km=self.margin_km, refine=self.refine,
                             speeds_mps=None if self.speeds_mps is None else tuple(self.speeds_mps))


class VirtualMooringSettings(SchemaModel):
    """Hold station at one target."""

    type: Literal["virtual_mooring"] = Field(description="hold one target")
    target: Position = Field(description="the station (decimal degrees)")
    radius_m: Number = Field(500.0, **_RADIUS)
    planner: Planner = Field("track", **_PLANNER)
    astar: AstarFields = Field(AstarFields(), description="the route planner (planner: astar)")

    def build(self):
        from engine.gplan.model import Mission

        return Mission(kind=self.type, targets=(self.target,), radius_m=self.radius_m, planner=self.planner,
                       astar=self.astar.build())


class LineControlSettings(SchemaModel):
    """Visit the targets in turn, looping: two targets shuttle A->B->A; list the way back for more (A, B, C, B). GENIoS holds the line between them."""

    type: Literal["line_control"] = Field(description="visit the targets in turn")
    targets: list[Position] = Field(min_length=2, description="the targets, in visiting order (decimal degrees)")
    radius_m: Number = Field(500.0, **_RADIUS)
    planner: Planner = Field("track", **_PLANNER)
    astar: AstarFields = Field(AstarFields(), description="the route planner (planner: astar), to the active target")

    @model_validator(mode="after")
    def _targets_apart(self) -> "LineControlSettings":
        from engine.geo import distance_m

        n = len(self.targets)
        for i in range(n if n > 2 else 1):
            j = (i + 1) % n
            gap = float(distance_m(*self.targets[i], *self.targets[j]))
            if gap <= self.radius_m:
                raise problem(f"coincides with targets[{i}] ({gap:.0f} m apart, within radius_m {self.radius_m:g} m): "
                              "consecutive targets must be farther apart than radius_m", at=("targets", j))
        return self

    def build(self):
        from engine.gplan.model import Mission

        return Mission(kind=self.type, targets=tuple(self.targets), radius_m=self.radius_m, planner=self.planner,
                       astar=self.astar.build())


MissionSpec = tagged_union((VirtualMooringSettings, LineControlSettings), "mission")


class VehicleSettings(SchemaModel):
    """The engine's model of the vehicle (the simulator's truth is in simulation:)."""

    speed_mps: Number = Field(0.3, ge=SLOWEST_SPEED_MPS, le=FASTEST_SPEED_MPS,
                              description="through-water horizontal speed (m/s)")
    surfacing_interval_h: Number = Field(4.0, gt=0, le=24, description="underwater time between surfacings (h), "
                                                                        "at most horizon_h")
    surface_time_min: Number = Field(12.0, ge=0, le=120, description="time at the surface, drifting, before the "
                                                                     "next dive (min)")
    waypoint_radius_m: Number = Field(100.0, ge=10, le=5000, description="list_when_wpt_dist written into the goto "
                                                                         "file: a waypoint is achieved within it (m)")
    current_correction: Flag = Field(False, description="whether the glider aims off by its own depth-averaged "
                                                        "current estimate")

    def build(self):
        from engine.gplan.model import GliderModel

        return GliderModel(speed_mps=self.speed_mps, surfacing_interval_s=self.surfacing_interval_h * 3600.0,
                           surface_time_s=self.surface_time_min * 60.0, waypoint_radius_m=self.waypoint_radius_m,
                           current_correction=self.current_correction)


class ForecastTrustSettings(SchemaModel):
    """When the surfacings keep missing their predictions, stop steering on the forecast (engine.checks.forecast_trust)."""

    misses: Whole = Field(3, ge=1, le=20, description="how many of the latest surfacings' prediction misses "
                                                      "are averaged")
    distrust_above_m: Number = Field(1400.0, gt=0, le=100_000, description="their mean above this: the engine "
                                     "says so, and in autonomous mode plans naive (aim at the target) until "
                                     "they come down (m)")
    trust_below_m: Number = Field(1000.0, gt=0, le=100_000, description="distrusted, their mean below this: "
                                  "GENIoS steers on the forecast again (m), less than distrust_above_m")
    worse_than_naive_m: Number = Field(100.0, ge=0, le=100_000, description="their mean more than this above "
                                       "the same surfacings' misses predicted on the glider's own current (what "
                                       "naive steers by): the forecast is worse than none, and in autonomous mode "
                                       "the engine steers as naive until it is no worse (m)")
    switch: Flag = Field(True, description="false: the engine still says when misses are large, but never "
                                           "stops steering on the forecast")

    @model_validator(mode="after")
    def _a_gap(self):
        if not self.trust_below_m < self.distrust_above_m:
            raise problem(f"must be less than distrust_above_m ({self.distrust_above_m:g}), got "
                          f"{self.trust_below_m:g}", at=("trust_below_m",))
        return self

    def build(self):
        from engine.checks.forecast_trust import TrustRules

        return TrustRules(misses=self.misses, distrust_above_m=self.distrust_above_m,
                          trust_below_m=self.trust_below_m, worse_than_naive_m=self.worse_than_naive_m,
                          enabled=self.switch)


class SafetySettings(SchemaModel):
    """Nothing is uploaded unless it passes all of these (checked on the goto file parsed back)."""

    max_first_waypoint_km: Number = Field(30.0, gt=0, le=500, description="the first waypoint's distance from the "
                                                                          "last GPS fix (km)")
    max_leg_km: Number = Field(30.0, gt=0, le=500, description="each waypoint-to-waypoint leg (km)")
    max_waypoints: Whole = Field(8, ge=1, le=8, description="waypoints in one goto file (the firmware takes 8)")
    operating_area: Polygon | None = Field(None, description="every waypoint and leg must lie inside (optional); "
                                                     f"the targets inside too, at least {CLEARANCE_M:g} m from its "
                                                     "edge (the planner's clearance)")
    exclusion_areas: list[Polygon] = Field([], description="every waypoint and leg must stay outside each; the "
                                                           f"targets too, at least {CLEARANCE_M:g} m from it")
    max_fix_age_h: Number = Field(6.0, ge=0.1, le=48, description="a fix older than this is never planned from, "
                                                                  "nor a plan made from it uploaded (h)")
    max_forecast_age_h: Number = Field(48.0, ge=1, le=24 * 30, description="a forecast (flow from files) issued "
                                                                           "longer ago than this is never planned "
                                                                           "on (h)")
    max_current_mps: Number = Field(MAX_CURRENT_MPS, gt=0, le=10, description="the strongest current GENIoS believes in: a "
                                    "forecast value faster than this at the glider is refused (a broken file, a "
                                    "wrong unit), and a fix farther from the last trusted one than the glider's "
                                    "speed plus this could carry it is never planned from (m/s)")
    max_distance_from_deployment_km: Number = Field(
        300.0, gt=0, le=20_000, description="a fix farther than this outside operating_area (or, without one, from "
        "the nearest mission target) is implausible (a 0 N 0 E fix, a flipped sign): recorded, never planned "
        "from (km)")

    def build(self):
        from engine.checks.safety import SafetyRules

        return SafetyRules(max_first_waypoint_km=self.max_first_waypoint_km, max_leg_km=self.max_leg_km,
                           max_waypoints=self.max_waypoints, operating_area=self.operating_area,
                           exclusion_areas=tuple(self.exclusion_areas), max_fix_age_h=self.max_fix_age_h,
                           max_forecast_age_h=self.max_forecast_age_h, max_current_mps=self.max_current_mps,
                           max_distance_from_deployment_km=self.max_distance_from_deployment_km)


class GliderSettings(SchemaModel):
    """One glider the engine navigates; each has its own mode, journal rows and lock."""

    name: GliderName = Field(description="the dockserver's folder name for the glider")
    dockserver: DockserverSettings = Field(description="where its dockserver folders are")
    mission: MissionSpec = Field(description="what the pilot wants: virtual_mooring or line_control")
    flow: FlowSpec = Field(DEFAULT_FLOW, description="the engine's FORECAST current (see Flow types); "
                                                     "default: no current")
    mode: Mode = Field("manual", description="the mode a new journal starts in; after the first start the "
                                             "journal's mode wins (change it with `genios mode set`)")
    controller: Controller = Field("genios", description="genios: flow-cancelling path tracking; "
                                                         "naive: aim straight at the target")
    glider: VehicleSettings = Field(VehicleSettings(), description="the engine's model of the vehicle")
    safety: SafetySettings = Field(SafetySettings(), description="the rules every upload must pass")
    forecast_trust: ForecastTrustSettings = Field(ForecastTrustSettings(), description="when prediction misses "
                                                  "stay large, stop steering on the forecast")

    coast_angle_deg: Number | None = Field(
        None, ge=0, lt=360, description="the along-shore direction at the glider's station, as a true bearing "
        "(degrees clockwise from north): the flow comparison (`genios flow compare`, the TUI, `genios report`'s "
        "flow figure) splits every current into along-shore "
        "(toward this bearing) and cross-shore (toward this bearing + 90) components; unset: east and north")
    flow_warning_mps: Number = Field(
        0.3, gt=0, le=5, description="the flow comparison (`genios flow compare`, the TUI's Flow comparison pane) "
        "flags a surfacing when both the glider's depth-averaged estimate and the prediction are faster than this "
        "(m/s)")

    @model_validator(mode="after")
    def _targets_where_the_glider_may_go(self) -> "GliderSettings":
        """A target the safety rules forbid could never be reached: refuse the file, not every plan.

        Nor one on an area's edge or just inside it: the planner keeps its waypoints CLEARANCE_M
        clear of every edge, so it could never steer the glider onto such a target.
        """
        from engine.gplan.rules import distance_to_edge_m
        from engine.checks.safety import point_in_polygon

        targets = [self.mission.target] if self.mission.type == "virtual_mooring" else list(self.mission.targets)
        key = ("target",) if self.mission.type == "virtual_mooring" else None
        found = []
        clear = (f"the planner keeps its waypoints {CLEARANCE_M:g} m clear of the edge, so it could never steer "
                 "the glider there")
        for i, (lat, lon) in enumerate(targets):
            at = ("mission",) + (key or ("targets", i))
            area = self.safety.operating_area
            if area is not None:
                edge_m = distance_to_edge_m(lat, lon, area)
                if not point_in_polygon(lat, lon, area):
                    found.append((at, f"[{lat:g}, {lon:g}] is outside safety.operating_area: the glider may never "
                                      "go there"))
                elif edge_m < CLEARANCE_M:
                    found.append((at, f"[{lat:g}, {lon:g}] is {edge_m:.0f} m from the edge of "
                                      f"safety.operating_area: {clear}"))
            for k, zone in enumerate(self.safety.exclusion_areas):
                if point_in_polygon(lat, lon, zone):
                    found.append((at, f"[{lat:g}, {lon:g}] is inside safety.exclusion_areas[{k}]: the glider may "
                                      "never go there"))
                elif (edge_m := distance_to_edge_m(lat, lon, zone)) < CLEARANCE_M:
                    found.append((at, f"[{lat:g}, {lon:g}] is {edge_m:.0f} m from safety.exclusion_areas[{k}]: "
                                      f"{clear}"))
        if found:
            raise problems(found)
        return self

    @model_validator(mode="after")
    def _the_loop_flies_one_speed(self) -> "GliderSettings":
        """planner: astar plans in the loop, where a goto file cannot set a speed: the route flies the glider's."""
        speeds = self.mission.astar.speeds_mps
        if self.mission.planner == "astar" and speeds is not None and set(speeds) != {self.glider.speed_mps}:
            raise problem(f"{speeds}: a Slocum goto file cannot command a speed (the mission's yo and pitch settings "
                          f"set it), so planner: astar plans at the glider's speed_mps ({self.glider.speed_mps:g}); "
                          "other speeds are for genios route only (planner: track, or genios route --speeds)",
                          at=("mission", "astar", "speeds_mps"))
        return self

    def build(self, written_flow: Any):
        return GliderConfig(
            name=self.name, dockserver=self.dockserver.build(), mission=self.mission.build(),
            flow_spec=dict(written_flow) if isinstance(written_flow, Mapping) else dict(DEFAULT_FLOW),
            flow=self.flow.build(), mode=self.mode, controller=self.controller, glider=self.glider.build(),
            safety=self.safety.build(), coast_angle_deg=self.coast_angle_deg, trust=self.forecast_trust.build(),
            flow_warning_mps=self.flow_warning_mps,
        )


@dataclass(frozen=True)
class ReportConfig:
    every_surfacing: bool
    out: Path | None        # None: <state_dir>/report


class ReportSettings(SchemaModel):
    """The figures, KML and CSV of `genios report`, refreshed by the running engine."""

    every_surfacing: Flag = Field(False, description="the headless engine rewrites the report after each "
                                                     "surfacing, in the background (a cycle never waits for it)")
    out: ConfigPath | None = Field(None, description="the folder it writes into, one subfolder per glider "
                                                     "(`<out>/<glider>/track.png`, ...); default: "
                                                     "`<state_dir>/report`")

    def build(self) -> ReportConfig:
        return ReportConfig(every_surfacing=self.every_surfacing, out=self.out)


def _surfacing_within_horizon(data: Mapping) -> list:
    """Each plan must reach the glider's next surfacing."""
    horizon = data.get("horizon_h", ConfigFile.model_fields["horizon_h"].default)
    gliders = data.get("gliders")
    if isinstance(horizon, bool) or not isinstance(horizon, (int, float)) or not isinstance(gliders, list):
        return []
    found = []
    for i, g in enumerate(gliders):
        vehicle = g.get("glider") if isinstance(g, Mapping) else None
        if not isinstance(vehicle, Mapping):
            vehicle = {}
        interval = vehicle.get("surfacing_interval_h", VehicleSettings.model_fields["surfacing_interval_h"].default)
        if not isinstance(interval, bool) and isinstance(interval, (int, float)) and interval > horizon:
            found.append((("gliders", i, "glider", "surfacing_interval_h"),
                          f"{interval:g} h is longer than the planning horizon horizon_h ({horizon:g} h)"))
    return found


class ConfigFile(SchemaModel):
    """A GENIoS configuration file."""

    state_dir: ConfigPath = Field("./state", description="the journal (journal.sqlite) and locks/; "
                                                         "--state-dir overrides it")
    poll_interval_s: Number = Field(10.0, ge=1, le=600, description="how often the dockserver is polled (s)")
    horizon_h: Number = Field(24.0, ge=1, le=48, description="how far ahead each plan predicts (h); "
                                                             "GENIoS used 12 or 24")
    gliders: Annotated[list[GliderSettings], NotEmpty("glider")] = Field(description="one entry per glider")
    simulation: SimulationSettings | None = Field(None, description="the simulated gliders and the true ocean "
                                                                    "(see Simulation settings)")
    report: ReportSettings = Field(ReportSettings(), description="figures refreshed while flying "
                                                                 "(see `genios report`)")
    alerts: AlertSettings = Field(AlertSettings(), description="who is called when the glider or the engine needs "
                                                               "a pilot, through what, and for what")

    @model_validator(mode="wrap")
    @classmethod
    def _across_gliders(cls, data, handler):
        return cross_checks(data, handler, unique_names("gliders"), _surfacing_within_horizon)

    def build(self, path: Path, raw: Mapping, *, state_dir: Path | str | None = None) -> GeniosConfig:
        raw_gliders = raw.get("gliders") or []
        return GeniosConfig(
            path=path, state_dir=Path(state_dir) if state_dir is not None else self.state_dir,
            poll_interval_s=self.poll_interval_s, horizon_h=self.horizon_h,
            gliders=tuple(g.build(raw_gliders[i].get("flow", DEFAULT_FLOW)) for i, g in enumerate(self.gliders)),
            simulation=self.simulation.build(raw.get("simulation")) if self.simulation is not None else None,
            alerts=self.alerts.build(),
            raw=dict(raw), report=self.report.build(),
        )


def load_config(path: Path | str, *, state_dir: Path | str | None = None) -> GeniosConfig:
    """Read and validate a configuration file; `state_dir` overrides the file's `state_dir`."""
    path = Path(path)
    doc = read_yaml(path)
    model = check(ConfigFile, doc.data, doc=doc, context={"base_dir": path.resolve().parent})
    return model.build(path, doc.data, state_dir=state_dir)
