"""`mission.astar`: the route planner's grid and horizon (engine/gplan/astar.py builds its AstarSettings from it)."""
from __future__ import annotations

from typing import Literal

from pydantic import Field, field_validator

from engine.schema import Number, SchemaModel, Whole, problem
from engine.settings.bounds import FASTEST_SPEED_MPS, SLOWEST_SPEED_MPS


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
    optimise_headings: bool = Field(True, description="then optimise the glider's through-water heading dive by "
                                                      "dive on its real schedule (dive, then drift at the surface) "
                                                      "through the same flow, keeping the result only when it "
                                                      "arrives sooner (engine/gplan/refine.py)")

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
                             optimise_headings=self.optimise_headings,
                             speeds_mps=None if self.speeds_mps is None else tuple(self.speeds_mps))
