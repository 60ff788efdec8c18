"""Glider path planning: the flow-cancelling heading, the motion prediction and the tracking planners."""
from engine.gplan.heading import flow_cancelling_heading, line_components, speed_made_good_mps
from engine.gplan.model import GliderModel, Leg, Mission, Plan
from engine.gplan.tracking import MAX_LEG_M, MAX_WAYPOINTS, plan_genios, plan_naive

__all__ = [
    "GliderModel", "Leg", "MAX_LEG_M", "MAX_WAYPOINTS", "Mission", "Plan", "flow_cancelling_heading",
    "line_components", "plan_genios", "plan_naive", "speed_made_good_mps",
]
