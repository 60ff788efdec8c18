"""The GENIoS configuration file: what the engine does for each glider.

The pydantic models here and in engine/settings/ (one module per section) are the schema
of the engine's keys (each documented at its field; config/README.md's key table is
generated from them by `genios config keys`).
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

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath
from typing import Annotated, Any, Literal, Mapping

from pydantic import Field, model_validator

from engine.settings.sfmc import SfmcSettings
from engine.settings.ssh import SshConfig, SshSettings
from engine.errors import ConfigError
from engine.flow.spec import FlowSpec
from engine.geo import distance_m, distance_to_edge_m, point_in_polygon
from engine.settings.alerts import AlertSettings
from engine.settings.astar import AstarFields
from engine.settings.safety import SafetySettings
from engine.settings.trust import ForecastTrustSettings
from engine.settings.vehicle import VehicleSettings
from engine.settings.bounds import CLEARANCE_M
from engine.settings.modes import MODES
from engine.settings.planner import DEFAULT_PLANNER, DESCRIPTION as PLANNER_DESCRIPTION, PLANNERS
from engine.settings.planner import OLD_CONTROLLERS, from_old_controller
from engine.settings.simulation import SimulationSettings
from engine.schema import (
    ConfigPath, Flag, NotEmpty, GliderName, Number, Position, SchemaModel, YamlDocument, check, cross_checked,
    describe, problem, problems, read_yaml, tagged_union, unique_names,
)

Mode = Literal[MODES]
Planner = Literal[PLANNERS]
DEFAULT_FLOW = {"type": "uniform", "u_mps": 0.0, "v_mps": 0.0}


# ---------------------------------------------------------------------------- runtime objects


@dataclass(frozen=True)
class DockserverConfig:
    """Where the glider's dockserver folders are: `<path>/<glider>/logs`, `to-glider`, ...

    `path` is on this machine, or on the dockserver (a PurePosixPath) when `ssh` says how to reach it;
    with `sfmc` there is no path: SFMC's web API names the folders.
    """

    path: Path | None
    ssh: SshConfig | None = None
    sfmc: Any = None         # engine.dockserver.sfmc_settings.SfmcConfig


@dataclass(frozen=True)
class GliderConfig:
    name: str
    dockserver: DockserverConfig
    mission: Any            # engine.gplan.model.Mission
    flow_spec: dict         # the engine's forecast flow, as written (for the journal and the TUI)
    flow: Any               # engine.flow.base.FlowField built from flow_spec
    mode: str               # the mode a new journal starts with; the journal's mode wins after that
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
    alerts: Any = None      # engine.settings.alerts.AlertConfig: who is called, and for what
    raw: dict = field(default_factory=dict, repr=False, compare=False)
    report: Any = None      # ReportConfig: figures refreshed by the running engine (None: off)
    notes: tuple[str, ...] = ()   # one line each, file:line first: old spellings the file still uses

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


def _remote_path_absolute(data: Mapping) -> list:
    """Over SSH the path is on the dockserver: relative (or ~) would be taken from this machine."""
    path = data.get("path")
    if data.get("sfmc") is not None:
        return [((k,), f"not used with sfmc (SFMC's API names the glider's folders): remove {k}")
                for k in ("path", "ssh") if data.get(k) is not None]
    if path is None:
        return [(("path",), "missing (required)")]     # as pydantic says it of every other key
    if data.get("ssh") is not None and isinstance(path, str) and not path.startswith("/"):
        return [(("path",), f"{path!r} must be an absolute path on the dockserver when ssh is set "
                            "(e.g. /var/opt/sfmc-dockserver/stations/default/gliders)")]
    return []


class DockserverSettings(SchemaModel):
    """Where the dockserver keeps the glider's folders."""

    path: ConfigPath | None = Field(None, description="the folder holding `<name>/logs`, `<name>/to-glider`, "
                                                      "`<name>/archive`: on this machine, or on the dockserver "
                                                      "(absolute) when `ssh` is set; not with `sfmc`")
    ssh: SshSettings | None = Field(None, description="how to reach the dockserver over SSH/SFTP; without it, "
                                                      "`path` is a folder on this machine")
    sfmc: SfmcSettings | None = Field(None, description="reach the dockserver through SFMC's web API instead "
                                                        "(no SSH needed)")

    _remote_path = cross_checked(_remote_path_absolute)

    def build(self) -> DockserverConfig:
        if self.sfmc is not None:
            return DockserverConfig(None, sfmc=self.sfmc.build())
        if self.ssh is None:
            return DockserverConfig(self.path)
        return DockserverConfig(PurePosixPath(str(self.path)), self.ssh.build())


_RADIUS = dict(gt=0, le=50_000, description="the glider is on station (at a target) within this range (m)")
_PLANNER = dict(description=PLANNER_DESCRIPTION)


class VirtualMooringSettings(SchemaModel):
    """Hold station at one target."""

    type: Literal["virtual_mooring"] = Field(description="hold one target")
    target: Position = Field(description="the station (decimal degrees)")
    radius_m: Number = Field(500.0, **_RADIUS)
    planner: Planner = Field(DEFAULT_PLANNER, **_PLANNER)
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
    planner: Planner = Field(DEFAULT_PLANNER, **_PLANNER)
    astar: AstarFields = Field(AstarFields(), description="the route planner (planner: astar), to the active target")

    @model_validator(mode="after")
    def _targets_apart(self) -> "LineControlSettings":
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


class GliderSettings(SchemaModel):
    """One glider the engine navigates; each has its own mode, journal rows and lock."""

    name: GliderName = Field(description="the dockserver's folder name for the glider")
    dockserver: DockserverSettings = Field(description="where its dockserver folders are")
    mission: MissionSpec = Field(description="what the pilot wants: virtual_mooring or line_control")
    flow: FlowSpec = Field(DEFAULT_FLOW, description="the engine's FORECAST current (see Flow types); "
                                                     "default: no current")
    mode: Mode = Field("manual", description="the mode a new journal starts in; after the first start the "
                                             "journal's mode wins (change it with `genios mode set`)")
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

    @model_validator(mode="before")
    @classmethod
    def _old_controller_key(cls, data):
        """`controller: genios|naive` is the old spelling of mission.planner (load_config notes where it is)."""
        if not isinstance(data, Mapping) or "controller" not in data:
            return data
        data = dict(data)
        old, mission = data.pop("controller"), data.get("mission")
        if old not in OLD_CONTROLLERS:
            raise problem(f"{describe(old)} is not genios or naive (controller is the old spelling of "
                          f"mission.planner: write mission.planner: {' | '.join(PLANNERS)})", at=("controller",))
        given = mission.get("planner") if isinstance(mission, Mapping) else None
        if not isinstance(mission, Mapping) or (given is not None and given not in PLANNERS):
            return data         # the mission's own checks say what is wrong with it
        planner = from_old_controller(old, given)
        if given is not None and planner != given:
            raise problem(f"{old} disagrees with mission.planner: {given} (controller is its old spelling): "
                          "remove controller", at=("controller",))
        return {**data, "mission": {**mission, "planner": planner}}

    @model_validator(mode="before")
    @classmethod
    def _ocean_models_over_the_dive(cls, data):
        """A 3-D ocean model with no depth_m is averaged over the depths this glider flies."""
        if not isinstance(data, Mapping) or not isinstance(data.get("flow"), Mapping):
            return data
        vehicle = data.get("glider") if isinstance(data.get("glider"), Mapping) else {}
        band = vehicle.get("dive_depths_m", VehicleSettings.model_fields["dive_depths_m"].default)
        if not (isinstance(band, (list, tuple)) and len(band) == 2):
            return data    # its own validator says what is wrong with it
        from engine.flow.spec import with_dive_depths

        return {**data, "flow": with_dive_depths(data["flow"], band)}

    @model_validator(mode="after")
    def _targets_where_the_glider_may_go(self) -> "GliderSettings":
        """A target the safety rules forbid could never be reached: refuse the file, not every plan.

        Nor one on an area's edge or just inside it: the planner keeps its waypoints CLEARANCE_M
        clear of every edge, so it could never steer the glider onto such a target.
        """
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
            flow=self.flow.build(), mode=self.mode, glider=self.glider.build(),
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

    _across_gliders = cross_checked(unique_names("gliders"), _surfacing_within_horizon)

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


def _old_spellings(doc: YamlDocument) -> tuple[str, ...]:
    """One line per old key the file still uses (it loaded, so each is one GliderSettings accepted)."""
    notes = []
    for i, g in enumerate(doc.data.get("gliders") or []):
        if not isinstance(g, Mapping) or "controller" not in g:
            continue
        given = g["mission"].get("planner")
        planner = from_old_controller(g["controller"], given)
        advice = ("remove it (mission.planner already says so)" if given is not None else
                  f"remove it ({planner} is the default)" if planner == DEFAULT_PLANNER else
                  f"write mission.planner: {planner} instead")
        notes.append(f"{doc.path}:{doc.line_of(('gliders', i, 'controller'))}: gliders[{i}].controller: "
                     f"{g['controller']} is the old spelling of mission.planner: {planner}; {advice}")
    return tuple(notes)


def load_config(path: Path | str, *, state_dir: Path | str | None = None) -> GeniosConfig:
    """Read and validate a configuration file; `state_dir` overrides the file's `state_dir`.

    Old spellings the file uses are in `notes` (the command layer prints them: engine.commands.common).
    """
    path = Path(path)
    doc = read_yaml(path)
    model = check(ConfigFile, doc.data, doc=doc, context={"base_dir": path.resolve().parent})
    config = model.build(path, doc.data, state_dir=state_dir)
    notes = _old_spellings(doc)
    return dataclasses.replace(config, notes=notes) if notes else config
