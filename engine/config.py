"""The GENIoS configuration file: what the engine does for each glider.

Every key is documented in `config/README.md`. Relative paths are taken from the
folder of the configuration file, so a config works wherever it is started from
(a systemd unit, a pilot's shell, CI). A file with any problem refuses to load:
every problem is listed, one line each, naming the file and the setting.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from engine.settings import Problems, Settings, load_yaml, parse_position

MODES = ("manual", "autonomous", "dry_run")
CONTROLLERS = ("genios", "naive")
MISSION_TYPES = ("virtual_mooring", "line_control")


@dataclass(frozen=True)
class DockserverConfig:
    """Where the glider's dockserver folders are: `<path>/<glider>/logs`, `to-glider`, ..."""

    path: Path


@dataclass(frozen=True)
class GliderConfig:
    name: str
    dockserver: DockserverConfig
    mission: Any            # engine.gplan.Mission
    flow_spec: dict         # the engine's forecast flow, as written (for the journal and the TUI)
    flow: Any               # engine.flow.base.FlowField built from flow_spec
    mode: str               # the mode a new journal starts with; the journal's mode wins after that
    controller: str
    glider: Any             # engine.gplan.GliderModel: the engine's model of the vehicle
    safety: Any             # engine.safety.SafetyRules


@dataclass(frozen=True)
class GeniosConfig:
    path: Path
    state_dir: Path
    poll_interval_s: float
    horizon_h: float
    gliders: tuple[GliderConfig, ...]
    simulation: Any = None  # engine.gsim.config.SimConfig, when the file has a `simulation:` section
    raw: dict = field(default_factory=dict, repr=False, compare=False)

    def glider(self, name: str | None) -> GliderConfig:
        """The named glider, or the only one; a one-line error otherwise."""
        from engine.errors import ConfigError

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


TOP_LEVEL_KEYS = ("state_dir", "poll_interval_s", "horizon_h", "gliders", "simulation")


def load_config(path: Path | str, *, state_dir: Path | str | None = None) -> GeniosConfig:
    """Read and validate a configuration file; `state_dir` overrides the file's `state_dir`."""
    path = Path(path)
    data = load_yaml(path)
    return parse_config(data, path, state_dir=state_dir)


def parse_config(data: dict, path: Path, *, state_dir: Path | str | None = None) -> GeniosConfig:
    problems = Problems(str(path))
    top = Settings(data, "", problems)
    base = path.resolve().parent

    state_text = top.text("state_dir", "./state")
    resolved_state = Path(state_dir) if state_dir is not None else _resolve(base, state_text or "./state")
    poll = top.number("poll_interval_s", 10.0, minimum=1.0, maximum=600.0)
    horizon = top.number("horizon_h", 24.0, minimum=1.0, maximum=48.0)

    gliders = tuple(_glider(g, base, horizon or 24.0) for g in top.items("gliders"))
    names = [g.name for g in gliders]
    for dup in sorted({n for n in names if names.count(n) > 1}):
        problems.add("gliders", f"glider {dup!r} is configured more than once")
    if not gliders and top.has("gliders"):
        problems.add("gliders", "no glider configured")

    simulation = None
    if top.has("simulation"):
        from engine.gsim.config import parse_simulation

        simulation = top.guard("simulation", lambda: parse_simulation(top.raw("simulation"), where="simulation"))
    top.reject_unknown(TOP_LEVEL_KEYS)
    problems.raise_if_any()
    return GeniosConfig(
        path=path, state_dir=resolved_state, poll_interval_s=poll, horizon_h=horizon, gliders=gliders, simulation=simulation, raw=data,
    )


def _glider(s: Settings, base: Path, horizon_h: float) -> GliderConfig:
    from engine.flow.spec import flow_from_spec
    from engine.gplan import GliderModel

    name = s.text("name")
    ds = s.section("dockserver")
    ds_path = ds.text("path")
    ds.reject_unknown(("path",))

    mission = _mission(s.section("mission"))
    flow_spec = s.raw("flow", {"type": "uniform", "u": 0.0, "v": 0.0})
    flow = s.guard("flow", lambda: flow_from_spec(flow_spec, where=s.path("flow")))
    mode = s.text("mode", "manual", choices=MODES)
    controller = s.text("controller", "genios", choices=CONTROLLERS)

    g = s.section("glider", required=False)
    speed = g.number("speed_mps", 0.3, positive=True, maximum=2.0)
    interval_h = g.number("surfacing_interval_h", 4.0, positive=True, maximum=24.0)
    surface_min = g.number("surface_time_min", 12.0, minimum=0.0, maximum=120.0)
    radius = g.number("waypoint_radius_m", 100.0, minimum=10.0)
    correction = g.flag("current_correction", False)
    g.reject_unknown()
    model = s.guard("glider", lambda: GliderModel(
        speed_mps=speed, surfacing_interval_s=interval_h * 3600.0, surface_time_s=surface_min * 60.0,
        waypoint_radius_m=radius, current_correction=correction,
    )) if None not in (speed, interval_h, surface_min, radius) else None
    if interval_h and interval_h > horizon_h:
        s.problems.add(g.path("surfacing_interval_h"),
                       f"{interval_h:g} h is longer than the planning horizon horizon_h ({horizon_h:g} h)")

    safety = _safety(s.section("safety", required=False))
    s.reject_unknown()
    return GliderConfig(
        name=name or "?", dockserver=DockserverConfig(_resolve(base, ds_path or ".")), mission=mission,
        flow_spec=flow_spec if isinstance(flow_spec, dict) else {}, flow=flow, mode=mode or "manual",
        controller=controller or "genios", glider=model, safety=safety,
    )


def _mission(m: Settings):
    from engine.gplan import Mission

    kind = m.text("type", choices=MISSION_TYPES)
    radius = m.number("radius_m", 500.0, positive=True)
    targets: list[tuple[float, float]] = []
    if kind == "virtual_mooring":
        target = m.position("target")
        targets = [target] if target else []
        m.reject_unknown(("type", "target", "radius_m"))
    elif kind == "line_control":
        raw = m.raw("targets")
        if isinstance(raw, list):
            for i, t in enumerate(raw):
                p = parse_position(t, f"{m.path('targets')}[{i}]", m.problems)
                if p:
                    targets.append(p)
            m.check(len(raw) >= 2, "targets", f"line control needs at least two targets, got {len(raw)}")
        elif raw is not None:
            m.problems.add(m.path("targets"), "expected a list of [lat, lon] targets")
        m.reject_unknown(("type", "targets", "radius_m"))
    if not targets or radius is None:
        return None
    return m.guard("type", lambda: Mission(kind=kind, targets=tuple(targets), radius_m=radius))


def _safety(s: Settings):
    from engine.safety import SafetyRules

    first = s.number("max_first_waypoint_km", 30.0, positive=True)
    leg = s.number("max_leg_km", 30.0, positive=True)
    count = s.number("max_waypoints", 8, minimum=1, maximum=8, integer=True)
    area = _polygon(s, "operating_area") if s.has("operating_area") else None
    exclusions = []
    for i, poly in enumerate(s.raw("exclusion_areas", []) or []):
        exclusions.append(_polygon_value(poly, f"{s.path('exclusion_areas')}[{i}]", s.problems))
    s.reject_unknown()
    return SafetyRules(
        max_first_waypoint_km=first or 30.0, max_leg_km=leg or 30.0, max_waypoints=count or 8,
        operating_area=area, exclusion_areas=tuple(p for p in exclusions if p),
    )


def _polygon(s: Settings, key: str):
    return _polygon_value(s.raw(key), s.path(key), s.problems)


def _polygon_value(value, where: str, problems: Problems):
    if not isinstance(value, list) or len(value) < 3:
        problems.add(where, "expected a polygon: a list of at least three [lat, lon] vertices")
        return None
    points = [parse_position(v, f"{where}[{i}]", problems) for i, v in enumerate(value)]
    return tuple(points) if all(points) else None


def _resolve(base: Path, text: str) -> Path:
    p = Path(text).expanduser()
    return p if p.is_absolute() else (base / p).resolve()
