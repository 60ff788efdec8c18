"""Flow fields: the FlowField contract, analytic fields and building them from configuration."""
from engine.flow.analytic import Bounded, DoubleGyre, Jet, RankineVortex, Sum, Uniform
from engine.flow.base import FlowField, FlowSample, FlowStatus, from_epoch_s, to_epoch_s
from engine.flow.spec import FLOW_TYPES, flow_from_spec
from engine.flow.tide import M2_PERIOD_S, Tide

__all__ = [
    "Bounded", "DoubleGyre", "FLOW_TYPES", "FlowField", "FlowSample", "FlowStatus", "Jet",
    "M2_PERIOD_S", "RankineVortex", "Sum", "Tide", "Uniform", "flow_from_spec",
    "from_epoch_s", "to_epoch_s",
]
