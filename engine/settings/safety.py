"""`gliders[].safety`: the rules every upload must pass, and the record the checks read."""
from __future__ import annotations

from dataclasses import dataclass

from pydantic import Field

from engine.flow.base import MAX_CURRENT_MPS
from engine.schema import Number, Polygon as PolygonSetting, SchemaModel, Whole, field_defaults
from engine.settings.bounds import CLEARANCE_M

Polygon = tuple[tuple[float, float], ...]   # (lat, lon) vertices, as the checks read them


class SafetySettings(SchemaModel):
    """Nothing is uploaded unless it passes all of these (checked on the goto file parsed back)."""

    max_first_waypoint_km: Number = Field(30.0, gt=0, le=500, description="the first waypoint's distance from the "
                                                                          "last GPS fix (km)")
    max_leg_km: Number = Field(30.0, gt=0, le=500, description="each waypoint-to-waypoint leg (km)")
    max_waypoints: Whole = Field(8, ge=1, le=8, description="waypoints in one goto file (the firmware takes 8)")
    operating_area: PolygonSetting | None = Field(None, description="every waypoint and leg must lie inside (optional); "
                                                     f"the targets inside too, at least {CLEARANCE_M:g} m from its "
                                                     "edge (the planner's clearance)")
    exclusion_areas: list[PolygonSetting] = Field([], description="every waypoint and leg must stay outside each; the "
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

    def build(self) -> "SafetyRules":
        return SafetyRules(**{**{name: getattr(self, name) for name in _D}, "exclusion_areas": tuple(self.exclusion_areas)})


_D = field_defaults(SafetySettings)


@dataclass(frozen=True)
class SafetyRules:
    """The safety section as the checks read it; its defaults are the section's."""

    max_first_waypoint_km: float = _D["max_first_waypoint_km"]  # first waypoint from the last good GPS fix
    max_leg_km: float = _D["max_leg_km"]  # each waypoint-to-waypoint leg
    max_waypoints: int = _D["max_waypoints"]
    operating_area: Polygon | None = _D["operating_area"]  # every waypoint must be inside
    exclusion_areas: tuple[Polygon, ...] = tuple(_D["exclusion_areas"])  # every waypoint and leg outside each
    max_fix_age_h: float = _D["max_fix_age_h"]  # a fix older than this is never planned from, nor its plan uploaded
    max_forecast_age_h: float = _D["max_forecast_age_h"]  # a forecast issued longer ago is never planned on
    max_current_mps: float = _D["max_current_mps"]  # the strongest believable current (engine.checks.plausibility)
    max_distance_from_deployment_km: float = _D["max_distance_from_deployment_km"]  # farther: implausible
