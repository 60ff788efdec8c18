"""Glider path planning: the flow-cancelling heading, the motion prediction and the tracking planners.

Import from the modules (engine.gplan.model, engine.gplan.tracking, ...); the names
below stay for the engine's cycle and configuration, which import them from here.
"""
from engine.gplan.model import GliderModel, Leg, Mission, Plan
from engine.gplan.naive import plan_naive
from engine.gplan.tracking import plan_genios

__all__ = ["GliderModel", "Leg", "Mission", "Plan", "plan_genios", "plan_naive"]
