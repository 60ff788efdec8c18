"""Fixtures for the simulator tests (helpers live in gsim_helpers.py)."""
from __future__ import annotations

import pytest

from gsim_helpers import START


@pytest.fixture
def grays_reef_flow() -> dict:
    """The shipped configuration's true flow (tide across the shelf + residual toward NNE)."""
    return {
        "type": "sum",
        "fields": [
            {"type": "tide", "major_mps": 0.2, "minor_mps": -0.05, "major_axis_deg": 300,
             "epoch": START, "reference": [31.40, -80.87], "amplitude_gradient_per_km": [-0.00433, 0.0025]},
            {"type": "uniform", "speed_mps": 0.10, "toward_deg": 30},
        ],
    }
