"""`gliders[].glider`: the engine's model of the vehicle (engine.gplan.model.GliderModel takes its defaults here)."""
from __future__ import annotations

from pydantic import Field

from engine.schema import DepthBand, Flag, Number, SchemaModel
from engine.settings.bounds import FASTEST_SPEED_MPS, SLOWEST_SPEED_MPS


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
    dive_depths_m: DepthBand = Field((0.0, 30.0), description="[top, bottom]: the depths the glider flies between "
                                     "(m); a 3-D ocean model (flow type ocean_model) is averaged over them "
                                     "unless it gives depth_m")

    def build(self):
        from engine.gplan.model import GliderModel

        return GliderModel(speed_mps=self.speed_mps, surfacing_interval_s=self.surfacing_interval_h * 3600.0,
                           surface_time_s=self.surface_time_min * 60.0, waypoint_radius_m=self.waypoint_radius_m,
                           current_correction=self.current_correction)
