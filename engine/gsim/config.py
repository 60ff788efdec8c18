"""The `simulation:` section of a GENIoS YAML file: who flies, from where, in what ocean.

Only `simulation:` is read here; other top-level keys belong to the engine and
are ignored. Every problem found is reported, one line each, naming the
setting (`config/x.yaml: simulation.gliders[0].dive.vertical_speed_mps: must be > 0, got 0`).

    simulation:
      seed: 1                   whole number; the same seed gives the same run, byte for byte
      start_time: 2023-03-10T00:00:00Z   ISO-8601 with a time zone (UTC recommended)
      flow: {...}               optional: the TRUE ocean for every glider (engine.flow.spec format)
      gliders:                  one or more
        - name: usf-sam         the dockserver folder name and Vehicle Name
          start: [31.40, -80.87]     [lat, lon] decimal degrees at start_time
          mission_name: genios.mi    printed as MissionName (default genios.mi)
          flow: {...}           the TRUE flow for this glider (overrides simulation.flow)
          dive:
            vertical_speed_mps: 0.15     > 0; dive and climb rate
            pitch_deg: 26                0 < pitch, pitch + attack < 90
            angle_of_attack_deg: 2.5     >= 0; through-water speed = w / tan(pitch + attack)
            min_depth_m: 3               top inflection of the yos (>= 0)
            max_depth_m: 30              bottom inflection (> min_depth_m)
            water_depth_m: 40            optional: flat bottom; with altitude_m it caps max depth
            altitude_m: 5                clearance kept above water_depth_m (default 5)
          surfacing:
            every_min: 240               surface this long after diving (or every_yos: N)
            every_yos: 10                surface after N yos (one of every_min / every_yos)
            surface_time_min: 12         from reaching the surface to diving again
            gps_fix_delay_s: 30          surface -> GPS fix
            call_delay_s: 40             GPS fix -> Iridium connection (log file stamp)
            printout_cycle_s: 60         surface dialog repeat period
            pickup_before_dive_s: 180    to-glider is taken this long before diving
            resume_before_dive_s: 60     Control-R and hang-up this long before diving
            start_with_surfacing: true   begin with a surfacing at start_time (else dive at once)
          gps_noise_m: 5                 1-sigma per axis of each fix (>= 0)
          current_correction: 1          u_use_current_correction: 0 off, 1 or 2 on (true/false too)
          goto:                          the waypoint list it starts flying
            waypoints: [[31.3, -80.1333]]    [lat, lon] rows, 1..8
            num_legs_to_run: -1          -1 loop, -2 traverse once, N > 0 legs
            initial_wpt: 0               index, -1 one after last achieved, -2 closest
            list_when_wpt_dist_m: 100    achieved within this range (>= 10)
          battery:
            voltage_v: 15.0              m_battery at start; falls 1.5 V over the capacity
            coulomb_amphr_total: 0       m_coulomb_amphr_total at start
            relative_charge_pct: 100     m_lithium_battery_relative_charge at start
            capacity_amphr: 780          what 100 % of relative charge is
            dive_current_a: 0.1          average draw underwater
            surface_current_a: 0.6       average draw at the surface (Iridium, GPS)
            vacuum_inhg: 8.0             m_vacuum
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from engine.errors import ConfigError
from engine.glider.goto_list import WaypointList, WaypointListError
from engine.gsim.kinematics import DiveProfile
from engine.settings import Problems, Settings, load_yaml

_NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
MAX_WAYPOINTS = 8


@dataclass(frozen=True)
class SurfacingPlan:
    """When the glider surfaces and what it does up there (seconds)."""

    every_s: float | None
    every_yos: int | None
    surface_time_s: float = 720.0
    gps_fix_delay_s: float = 30.0
    call_delay_s: float = 40.0
    printout_cycle_s: float = 60.0
    pickup_before_dive_s: float = 180.0
    resume_before_dive_s: float = 60.0
    start_with_surfacing: bool = True

    # the first dialog comes this long after carrier detect
    FIRST_DIALOG_S = 20.0


@dataclass(frozen=True)
class Battery:
    voltage_v: float = 15.0
    coulomb_amphr_total: float = 0.0
    relative_charge_pct: float = 100.0
    capacity_amphr: float = 780.0
    dive_current_a: float = 0.1
    surface_current_a: float = 0.6
    vacuum_inhg: float = 8.0


@dataclass(frozen=True)
class GliderSim:
    """One simulated glider, validated."""

    name: str
    start_lat: float
    start_lon: float
    dive: DiveProfile
    surfacing: SurfacingPlan
    goto: WaypointList
    flow: Any                       # engine.flow.base.FlowField: the truth
    flow_spec: Any = None
    gps_noise_m: float = 5.0
    current_correction: int = 1     # u_use_current_correction
    battery: Battery = Battery()
    mission_name: str = "genios.mi"


@dataclass(frozen=True)
class SimConfig:
    seed: int
    start_time: datetime            # aware UTC
    gliders: tuple[GliderSim, ...]

    @property
    def start_time_s(self) -> float:
        return self.start_time.timestamp()

    def glider(self, name: str) -> GliderSim:
        for g in self.gliders:
            if g.name == name:
                return g
        raise KeyError(name)


class _Problems(Problems):
    """Problems that may not know their file (the engine's loader adds it)."""

    def add(self, where: str, message: str) -> None:
        self.lines.append(f"{self.source}: {where}: {message}" if self.source else f"{where}: {message}")


def load_sim_config(path: Path | str) -> SimConfig:
    """Read the `simulation:` section of a YAML file (other top-level keys are ignored)."""
    data = load_yaml(path)
    if "simulation" not in data:
        raise ConfigError(f"{path}: simulation: missing (the file has no simulation section)")
    return parse_simulation(data["simulation"], where="simulation", source=str(path))


def parse_simulation(section: Any, where: str = "simulation", source: str = "") -> SimConfig:
    """Validate a `simulation:` mapping; ConfigError lists every problem, one line each."""
    problems = _Problems(source)
    top = Settings(section, where, problems)
    seed = top.number("seed", 0, integer=True)
    start_time = _start_time(top)
    shared_flow = top.raw("flow", None)
    gliders = []
    for g in top.items("gliders"):
        glider = _glider(g, shared_flow, top)
        if glider is not None:
            gliders.append(glider)
    if top.has("gliders") and isinstance(top.data.get("gliders"), list) and not top.data["gliders"]:
        problems.add(top.path("gliders"), "no glider configured")
    names = [g.name for g in gliders]
    for dup in sorted({n for n in names if names.count(n) > 1}):
        problems.add(top.path("gliders"), f"glider {dup!r} is configured more than once")
    top.reject_unknown(("seed", "start_time", "flow", "gliders"))
    problems.raise_if_any()
    return SimConfig(seed=int(seed), start_time=start_time, gliders=tuple(gliders))


def _start_time(top: Settings) -> datetime | None:
    value = top.raw("start_time")
    if value is None:
        return None
    where = top.path("start_time")
    if isinstance(value, str):
        try:
            value = datetime.fromisoformat(value.strip().replace("Z", "+00:00"))
        except ValueError:
            top.problems.add(where, f"expected an ISO-8601 time such as 2023-03-10T00:00:00Z, got {value!r}")
            return None
    if not isinstance(value, datetime):
        top.problems.add(where, f"expected an ISO-8601 time such as 2023-03-10T00:00:00Z, got {value!r}")
        return None
    if value.tzinfo is None or value.utcoffset() is None:
        top.problems.add(where, "needs a time zone (write Z for UTC)")
        return None
    return value.astimezone(timezone.utc)


def _glider(s: Settings, shared_flow: Any, top: Settings) -> GliderSim | None:
    before = len(s.problems.lines)
    name = s.text("name")
    if name is not None and not _NAME_RE.match(name):
        s.problems.add(s.path("name"), f"{name!r} must be a plain folder name (letters, digits, _ . -)")
    start = s.position("start")
    mission_name = s.text("mission_name", "genios.mi")
    dive = _dive(s.section("dive", required=False))
    surfacing = _surfacing(s.section("surfacing", required=False), dive)
    gps_noise = s.number("gps_noise_m", 5.0, minimum=0.0)
    correction = _correction(s)
    goto = _goto(s.section("goto"))
    battery = _battery(s.section("battery", required=False))

    flow_spec = s.raw("flow", None)
    flow = None
    if flow_spec is None and shared_flow is None:
        s.problems.add(s.path("flow"), f"missing (give the true flow here or in {top.path('flow')})")
    else:
        from engine.flow.spec import flow_from_spec

        key, spec, owner = ("flow", flow_spec, s) if flow_spec is not None else ("flow", shared_flow, top)
        flow = owner.guard(key, lambda: flow_from_spec(spec, where=owner.path(key)))
    s.reject_unknown(("name", "start", "mission_name", "dive", "surfacing", "gps_noise_m",
                      "current_correction", "goto", "battery", "flow"))
    if len(s.problems.lines) > before or None in (name, start, dive, surfacing, goto, flow):
        return None
    return GliderSim(
        name=name, start_lat=start[0], start_lon=start[1], dive=dive, surfacing=surfacing,
        goto=goto, flow=flow, flow_spec=flow_spec if flow_spec is not None else shared_flow,
        gps_noise_m=gps_noise, current_correction=correction, battery=battery, mission_name=mission_name,
    )


def _dive(d: Settings) -> DiveProfile | None:
    w = d.number("vertical_speed_mps", 0.15, positive=True, maximum=1.0)
    pitch = d.number("pitch_deg", 26.0, positive=True, maximum=80.0)
    attack = d.number("angle_of_attack_deg", 2.5, minimum=0.0, maximum=10.0)
    min_depth = d.number("min_depth_m", 3.0, minimum=0.0)
    max_depth = d.number("max_depth_m", 30.0, positive=True, maximum=1000.0)
    water_depth = d.number("water_depth_m", None, positive=True)
    altitude = d.number("altitude_m", 5.0, minimum=0.0)
    d.reject_unknown(("vertical_speed_mps", "pitch_deg", "angle_of_attack_deg", "min_depth_m",
                      "max_depth_m", "water_depth_m", "altitude_m"))
    if None in (w, pitch, attack, min_depth, max_depth, altitude):
        return None
    if pitch + attack >= 89.0:
        d.problems.add(d.path("angle_of_attack_deg"), f"pitch + attack must stay below 89 deg, got {pitch + attack:g}")
        return None
    deepest = max_depth
    if water_depth is not None:
        deepest = min(max_depth, water_depth - altitude)
    if not deepest > min_depth:
        key = "max_depth_m" if water_depth is None else "water_depth_m"
        d.problems.add(d.path(key), f"the deepest inflection ({deepest:g} m) must be below min_depth_m ({min_depth:g} m)")
        return None
    return DiveProfile(w, pitch, attack, min_depth, deepest)


def _surfacing(s: Settings, dive: DiveProfile | None) -> SurfacingPlan | None:
    every_min = s.number("every_min", None, positive=True)
    every_yos = s.number("every_yos", None, integer=True, minimum=1)
    surface_min = s.number("surface_time_min", 12.0, positive=True, maximum=600.0)
    fix = s.number("gps_fix_delay_s", 30.0, minimum=1.0)
    call = s.number("call_delay_s", 40.0, minimum=1.0)
    cycle = s.number("printout_cycle_s", 60.0, minimum=5.0, maximum=600.0)
    pickup = s.number("pickup_before_dive_s", 180.0, minimum=1.0)
    resume = s.number("resume_before_dive_s", 60.0, minimum=1.0)
    start = s.flag("start_with_surfacing", True)
    s.reject_unknown(("every_min", "every_yos", "surface_time_min", "gps_fix_delay_s", "call_delay_s",
                      "printout_cycle_s", "pickup_before_dive_s", "resume_before_dive_s", "start_with_surfacing"))
    if (every_min is None) == (every_yos is None):
        if s.has("every_min") == s.has("every_yos"):
            s.problems.add(s.where, "give exactly one of every_min or every_yos")
        return None
    if None in (surface_min, fix, call, cycle, pickup, resume):
        return None
    surface_s = surface_min * 60.0
    if not pickup > resume:
        s.problems.add(s.path("pickup_before_dive_s"), f"must be more than resume_before_dive_s ({resume:g} s)")
        return None
    first_dialog = fix + call + SurfacingPlan.FIRST_DIALOG_S
    room = surface_s - resume
    if first_dialog + cycle >= room or first_dialog >= surface_s - pickup:
        s.problems.add(
            s.path("surface_time_min"),
            f"{surface_min:g} min is too short: the fix, the call and two dialogs "
            f"({first_dialog + cycle:g} s) must fit before the file pickup and Control-R "
            f"({pickup:g} s and {resume:g} s before diving)")
        return None
    return SurfacingPlan(
        every_s=None if every_min is None else every_min * 60.0, every_yos=every_yos,
        surface_time_s=surface_s, gps_fix_delay_s=fix, call_delay_s=call, printout_cycle_s=cycle,
        pickup_before_dive_s=pickup, resume_before_dive_s=resume, start_with_surfacing=start,
    )


def _correction(s: Settings) -> int:
    value = s.raw("current_correction", 1)
    if isinstance(value, bool):
        return int(value)
    if isinstance(value, int) and value in (0, 1, 2):
        return value
    s.problems.add(s.path("current_correction"), f"expected 0, 1, 2, true or false, got {value!r}")
    return 0


def _goto(g: Settings) -> WaypointList | None:
    rows = g.raw("waypoints")
    legs = g.number("num_legs_to_run", -1, integer=True)
    initial = g.number("initial_wpt", 0, integer=True)
    dist = g.number("list_when_wpt_dist_m", 100.0, minimum=10.0)
    g.reject_unknown(("waypoints", "num_legs_to_run", "initial_wpt", "list_when_wpt_dist_m"))
    waypoints = []
    if rows is not None:
        if not isinstance(rows, list) or not 1 <= len(rows) <= MAX_WAYPOINTS:
            g.problems.add(g.path("waypoints"), f"expected a list of 1..{MAX_WAYPOINTS} [lat, lon] rows")
            return None
        from engine.settings import parse_position

        for i, row in enumerate(rows):
            pos = parse_position(row, f"{g.path('waypoints')}[{i}]", g.problems)
            if pos is None:
                return None
            waypoints.append(pos)
    if rows is None or None in (legs, initial, dist):
        return None
    try:
        return WaypointList(tuple(waypoints), num_legs_to_run=legs, initial_wpt=initial,
                            list_when_wpt_dist_m=dist, source=g.where)
    except WaypointListError as exc:
        g.problems.add_line(str(exc) if not g.problems.source else f"{g.problems.source}: {exc}")
        return None


def _battery(b: Settings) -> Battery:
    d = Battery()
    values = {
        "voltage_v": b.number("voltage_v", d.voltage_v, positive=True, maximum=40.0),
        "coulomb_amphr_total": b.number("coulomb_amphr_total", d.coulomb_amphr_total, minimum=0.0),
        "relative_charge_pct": b.number("relative_charge_pct", d.relative_charge_pct, minimum=0.0, maximum=100.0),
        "capacity_amphr": b.number("capacity_amphr", d.capacity_amphr, positive=True),
        "dive_current_a": b.number("dive_current_a", d.dive_current_a, minimum=0.0),
        "surface_current_a": b.number("surface_current_a", d.surface_current_a, minimum=0.0),
        "vacuum_inhg": b.number("vacuum_inhg", d.vacuum_inhg, minimum=0.0, maximum=30.0),
    }
    b.reject_unknown(tuple(values))
    return Battery(**{k: (float(v) if v is not None else getattr(d, k)) for k, v in values.items()})
