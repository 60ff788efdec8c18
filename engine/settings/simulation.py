"""The `simulation:` section: who flies, from where, in what ocean (the true one, apart from the forecast).

Every key is documented at its field (config/README.md's table is generated from them);
`SimulationSettings.build()` makes the simulator's runtime objects (engine.gsim.config).
"""
from __future__ import annotations

from typing import Annotated, Any, Mapping

from pydantic import Field, PlainValidator, field_validator, model_validator

from engine.flow.spec import FlowSpec
from engine.schema import (
    DocType, Flag, GliderName, NotEmpty, Number, Position, SchemaModel, Text, UtcTime, Whole, cross_checked,
    describe, format_loc, problem, unique_names,
)
from engine.settings.bounds import CLIP_SIGMA, FIRST_DIALOG_S
from engine.slocum.goto import MAX_WAYPOINTS


class DiveSettings(SchemaModel):
    """The saw-tooth yos the simulated glider flies."""

    vertical_speed_mps: Number = Field(0.15, gt=0, le=1.0, description="dive and climb rate (m/s)")
    pitch_deg: Number = Field(26.0, gt=0, le=80, description="glide angle below horizontal (degrees); "
                                                              "pitch + attack must stay below 89")
    angle_of_attack_deg: Number = Field(2.5, ge=0, le=10, description="added to the pitch: through-water speed is "
                                                                      "vertical_speed / tan(pitch + attack)")
    min_depth_m: Number = Field(3.0, ge=0, le=1000, description="top inflection of the yos (m)")
    max_depth_m: Number = Field(30.0, gt=0, le=1000, description="bottom inflection (m), deeper than min_depth_m")
    water_depth_m: Number | None = Field(None, gt=0, le=11000, description="a flat bottom (m), optional: the deepest "
                                                                           "inflection is then at most water_depth_m - altitude_m")
    altitude_m: Number = Field(5.0, ge=0, le=100, description="clearance kept above water_depth_m (m)")

    @model_validator(mode="after")
    def _a_yo_fits(self) -> "DiveSettings":
        if self.pitch_deg + self.angle_of_attack_deg >= 89.0:
            raise problem(f"pitch + attack must stay below 89 deg, got {self.pitch_deg + self.angle_of_attack_deg:g}",
                          at=("angle_of_attack_deg",))
        if not self.deepest_m > self.min_depth_m:
            key = "max_depth_m" if self.water_depth_m is None else "water_depth_m"
            raise problem(f"the deepest inflection ({self.deepest_m:g} m) must be below min_depth_m "
                          f"({self.min_depth_m:g} m)", at=(key,))
        return self

    @property
    def deepest_m(self) -> float:
        if self.water_depth_m is None:
            return self.max_depth_m
        return min(self.max_depth_m, self.water_depth_m - self.altitude_m)

    def build(self) -> DiveProfile:
        from engine.gsim.kinematics import DiveProfile

        return DiveProfile(self.vertical_speed_mps, self.pitch_deg, self.angle_of_attack_deg, self.min_depth_m,
                           self.deepest_m)


class SurfacingSettings(SchemaModel):
    """When the glider surfaces and what it does up there; give every_min or every_yos."""

    every_min: Number | None = Field(None, gt=0, description="surface this long after diving (min); or every_yos")
    every_yos: Whole | None = Field(None, ge=1, description="surface after this many yos; or every_min")
    surface_time_min: Number = Field(12.0, gt=0, le=600, description="from reaching the surface to diving again (min)")
    gps_fix_delay_s: Number = Field(30.0, ge=1, description="surface to GPS fix (s)")
    call_delay_s: Number = Field(40.0, ge=1, description="GPS fix to the Iridium connection, the log file's "
                                                         "time stamp (s)")
    printout_cycle_s: Number = Field(60.0, ge=5, le=600, description="the surface dialog repeats this often (s)")
    pickup_before_dive_s: Number = Field(180.0, ge=1, description="to-glider is taken this long before diving (s)")
    resume_before_dive_s: Number = Field(60.0, ge=1, description="Control-R and hang-up this long before diving (s), "
                                                                 "less than pickup_before_dive_s")
    start_with_surfacing: Flag = Field(True, description="begin with a surfacing at start_time (else dive at once)")

    @model_validator(mode="after")
    def _a_surfacing_fits(self) -> "SurfacingSettings":
        if (self.every_min is None) == (self.every_yos is None):
            raise problem("give exactly one of every_min or every_yos")
        if not self.pickup_before_dive_s > self.resume_before_dive_s:
            raise problem(f"must be more than resume_before_dive_s ({self.resume_before_dive_s:g} s)",
                          at=("pickup_before_dive_s",))
        surface_s = self.surface_time_min * 60.0
        first_dialog = self.gps_fix_delay_s + self.call_delay_s + FIRST_DIALOG_S
        if (first_dialog + self.printout_cycle_s >= surface_s - self.resume_before_dive_s
                or first_dialog >= surface_s - self.pickup_before_dive_s):
            raise problem(
                f"{self.surface_time_min:g} min is too short: the fix, the call and two dialogs "
                f"({first_dialog + self.printout_cycle_s:g} s) must fit before the file pickup and Control-R "
                f"({self.pickup_before_dive_s:g} s and {self.resume_before_dive_s:g} s before diving)",
                at=("surface_time_min",))
        return self

    def build(self) -> SurfacingPlan:
        from engine.gsim.config import SurfacingPlan

        return SurfacingPlan(
            every_s=None if self.every_min is None else self.every_min * 60.0, every_yos=self.every_yos,
            surface_time_s=self.surface_time_min * 60.0, gps_fix_delay_s=self.gps_fix_delay_s,
            call_delay_s=self.call_delay_s, printout_cycle_s=self.printout_cycle_s,
            pickup_before_dive_s=self.pickup_before_dive_s, resume_before_dive_s=self.resume_before_dive_s,
            start_with_surfacing=self.start_with_surfacing,
        )


class GotoSettings(SchemaModel):
    """The waypoint list the glider flies until a goto file replaces it."""

    waypoints: list[Position] = Field(min_length=1, max_length=MAX_WAYPOINTS, description="[lat, lon] rows")
    num_legs_to_run: Whole = Field(-1, description="-1 loop, -2 traverse once, N > 0 that many legs")
    initial_wpt: Whole = Field(0, ge=-2, description="the waypoint flown first: an index, -1 one after the last "
                                                      "achieved, -2 the closest")
    list_when_wpt_dist_m: Number = Field(100.0, ge=10, le=5000, description="a waypoint is achieved within this "
                                                                             "range (m)")

    @field_validator("num_legs_to_run")
    @classmethod
    def _legs(cls, value: int) -> int:
        if value == 0 or value < -2:
            raise problem(f"must be -1 (loop), -2 (traverse once) or a number of legs > 0, got {value}")
        return value

    @model_validator(mode="after")
    def _initial_is_a_row(self) -> "GotoSettings":
        if self.initial_wpt >= len(self.waypoints):
            raise problem(f"must be -2, -1 or an index 0..{len(self.waypoints) - 1} of the waypoints, "
                          f"got {self.initial_wpt}", at=("initial_wpt",))
        return self

    def build(self, source: str) -> WaypointList:
        from engine.glider.goto_list import WaypointList

        return WaypointList(tuple(self.waypoints), num_legs_to_run=self.num_legs_to_run, initial_wpt=self.initial_wpt,
                            list_when_wpt_dist_m=self.list_when_wpt_dist_m, source=source)


class BatterySettings(SchemaModel):
    """The health lines of the surface dialog (slow trends, no physics)."""

    voltage_v: Number = Field(15.0, gt=0, le=40, description="m_battery at the start; falls 1.5 V over the capacity")
    coulomb_amphr_total: Number = Field(0.0, ge=0, description="m_coulomb_amphr_total at the start")
    relative_charge_pct: Number = Field(100.0, ge=0, le=100, description="m_lithium_battery_relative_charge at the start")
    capacity_amphr: Number = Field(780.0, gt=0, description="what 100 % of relative charge is (Ah)")
    dive_current_a: Number = Field(0.1, ge=0, description="average draw underwater (A)")
    surface_current_a: Number = Field(0.6, ge=0, description="average draw at the surface: Iridium, GPS (A)")
    vacuum_inhg: Number = Field(8.0, ge=0, le=30, description="m_vacuum (inHg)")

    def build(self) -> Battery:
        from engine.gsim.config import Battery

        return Battery(**self.model_dump())


class ImperfectionSettings(SchemaModel):
    """How the simulated glider differs from the engine's model of it, drawn per dive from the seed.

    All zero (the default, and when the section is absent) keeps gsim's glider the exact twin of
    the engine's model; engine/gsim/imperfections.py says what each one does.
    """

    speed_spread_mps: Number = Field(0.0, ge=0, le=0.5, description=(
        "1-sigma of each dive's through-water speed about the dive: settings' speed (m/s; normal, clipped at 3 "
        "sigma, so p10-p90 is the speed +- 1.28 sigma). The glider measures it: its dead reckoning and "
        "m_avg_speed use it, the engine's model does not. Sunfish 2022: p10-p90 0.19-0.27 m/s about 0.24"))
    compass_bias_deg: Number = Field(0.0, ge=-30, le=30, description=(
        "the heading the glider truly flies minus the one its compass reads (degrees, clockwise positive), "
        "every dive; its dead reckoning, and so its current estimate m_water_vx/vy, follow the compass"))
    compass_spread_deg: Number = Field(0.0, ge=0, le=20, description=(
        "1-sigma per-dive jitter added to compass_bias_deg (degrees; normal, clipped at 3 sigma)"))
    underwater_time_spread: Number = Field(0.0, ge=0, le=0.3, description=(
        "1-sigma of each dive's length as a fraction of the configured one (normal, clipped at 3 sigma); with "
        "surfacing.every_yos the yo count is drawn (rounded, at least 1) and the time follows it. "
        "Sunfish 2022: 0.065 of its 10.5 h"))
    missed_surfacing_probability: Number = Field(0.0, ge=0, lt=1, description=(
        "chance that a surfacing's Iridium call fails: a GPS fix and a new current estimate but no log and "
        "no to-glider pickup; the glider dives again after surface_time_min on the list it has, and calls at "
        "the next surfacing, one interval later. The surfacing at start_time always connects"))

    def build(self) -> Imperfections:
        from engine.gsim.imperfections import Imperfections

        return Imperfections(**self.model_dump())


def _correction(value: Any) -> int:
    if isinstance(value, bool):
        return int(value)
    if isinstance(value, int) and value in (0, 1, 2):
        return value
    raise problem(f"expected 0, 1, 2, true or false, got {describe(value)}")


Correction = Annotated[int, PlainValidator(_correction, json_schema_input_type=int), DocType("0 | 1 | 2 | true/false")]


class SimGliderSettings(SchemaModel):
    """One simulated glider."""

    name: GliderName = Field(description="the dockserver folder name and the log's Vehicle Name")
    start: Position = Field(description="where the glider is at start_time (decimal degrees)")
    mission_name: Text = Field("genios.mi", description="printed as MissionName in the surface dialog")
    flow: FlowSpec | None = Field(None, description="the TRUE flow for this glider (overrides simulation.flow)")
    dive: DiveSettings = Field(DiveSettings(), description="the yos")
    surfacing: SurfacingSettings = Field(description="when it surfaces")
    gps_noise_m: Number = Field(5.0, ge=0, le=1000, description="1-sigma error of each GPS fix, per axis (m)")
    current_correction: Correction = Field(1, description="u_use_current_correction: 0 off, 1 or 2 on "
                                                          "(the glider aims off by its own current estimate)")
    goto: GotoSettings = Field(description="the waypoint list it starts flying")
    battery: BatterySettings = Field(BatterySettings(), description="the dialog's battery lines")
    imperfections: ImperfectionSettings = Field(ImperfectionSettings(), description=(
        "how the simulated glider differs from the engine's model of it (absent: not at all, the exact twin)"))

    @model_validator(mode="before")
    @classmethod
    def _true_ocean_over_the_dive(cls, data):
        """A 3-D ocean model as the true ocean, with no depth_m, is averaged over the depths this glider's
        yos span: the surface to the bottom inflection (its m_water_vx is the mean over the whole dive)."""
        if not isinstance(data, Mapping) or not isinstance(data.get("flow"), Mapping):
            return data
        dive = data.get("dive") if isinstance(data.get("dive"), Mapping) else {}
        deepest = dive.get("max_depth_m", DiveSettings.model_fields["max_depth_m"].default)
        if isinstance(deepest, bool) or not isinstance(deepest, (int, float)) or deepest <= 0:
            return data    # its own validator says what is wrong with it
        from engine.flow.spec import with_dive_depths

        return {**data, "flow": with_dive_depths(data["flow"], (0.0, float(deepest)))}

    @model_validator(mode="after")
    def _speed_stays_positive(self) -> "SimGliderSettings":
        speed = self.dive.build().horizontal_speed_mps
        if not CLIP_SIGMA * self.imperfections.speed_spread_mps < speed:
            raise problem(f"{CLIP_SIGMA:g} sigma must stay below the dive's speed ({speed:.3f} m/s), got "
                          f"{self.imperfections.speed_spread_mps:g}", at=("imperfections", "speed_spread_mps"))
        return self


def _true_flow_given(data: Mapping) -> list:
    if data.get("flow") is not None or not isinstance(data.get("gliders"), list):
        return []
    return [(("gliders", i, "flow"), "missing (give the true flow here or in simulation.flow)")
            for i, g in enumerate(data["gliders"]) if isinstance(g, Mapping) and g.get("flow") is None]


class SimulationSettings(SchemaModel):
    """The simulated gliders and the true ocean (`genios gsim run`, `genios simulate`)."""

    seed: Whole = Field(0, ge=0, description="the same seed gives the same run, byte for byte")
    start_time: UtcTime = Field(description="when the simulation starts (UTC recommended)")
    flow: FlowSpec | None = Field(None, description="the TRUE ocean for every glider without a flow of its own")
    gliders: Annotated[list[SimGliderSettings], NotEmpty("glider")] = Field(description="the simulated gliders")
    speedup: Number = Field(1.0, gt=0, le=100_000, description="`genios engine run` (and `genios tui`) fly the "
                            "simulated gliders beside the engine on the wall clock this many times faster than real "
                            "time, in the dockserver tree <state_dir>/dockserver; the engine's clock is the simulation's "
                            "(240: a 4-hour dive a minute)")

    _across_gliders = cross_checked(unique_names("gliders"), _true_flow_given)

    def build(self, raw: Mapping | None = None, where: str = "simulation") -> SimConfig:
        """The runtime SimConfig; `raw` is the section as written (its flows go to GliderSim.flow_spec)."""
        from engine.gsim.config import GliderSim, SimConfig

        raw_gliders = raw.get("gliders") if isinstance(raw, Mapping) else None
        shared_spec = raw.get("flow") if isinstance(raw, Mapping) else None
        gliders = []
        for i, g in enumerate(self.gliders):
            written = raw_gliders[i] if isinstance(raw_gliders, list) and i < len(raw_gliders) else {}
            flow = g.flow if g.flow is not None else self.flow
            gliders.append(GliderSim(
                name=g.name, start_lat=g.start[0], start_lon=g.start[1], dive=g.dive.build(),
                surfacing=g.surfacing.build(), goto=g.goto.build(format_loc(("gliders", i, "goto"), where)),
                flow=flow.build(), flow_spec=written.get("flow") if written.get("flow") is not None else shared_spec,
                gps_noise_m=g.gps_noise_m, current_correction=g.current_correction, battery=g.battery.build(),
                mission_name=g.mission_name, imperfections=g.imperfections.build(),
            ))
        return SimConfig(seed=self.seed, start_time=self.start_time, gliders=tuple(gliders), speedup=self.speedup)


