"""Glider path planning: the flow-cancelling heading, the motion prediction and the tracking planners.

Import from the modules: engine.gplan.model (GliderModel, Mission, Plan), tracking
(plan_genios), naive (plan_naive), planner, predict, rules, heading.
"""
