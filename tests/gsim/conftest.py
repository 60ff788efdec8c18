"""Helpers for the simulator tests: small configurations built as the YAML would be."""
from __future__ import annotations

import copy
from pathlib import Path

import pytest

from engine.gsim.clock import VirtualClock
from engine.gsim.config import parse_simulation
from engine.gsim.glider import Simulation

START = "2023-03-10T00:00:00Z"
STILL = {"type": "uniform", "u_mps": 0.0, "v_mps": 0.0}


def glider_spec(**over) -> dict:
    """A glider mapping on the Gray's Reef shelf; keyword arguments replace top-level keys."""
    spec = {
        "name": "usf-sam",
        "start": [31.40, -80.87],
        "surfacing": {"every_min": 240, "surface_time_min": 12},
        "gps_noise_m": 5,
        "goto": {"waypoints": [[31.30, -80.1333]]},
        "flow": copy.deepcopy(STILL),
    }
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(spec.get(key), dict) and key != "flow":
            spec[key] = {**spec[key], **value}
        else:
            spec[key] = value
    return spec


def sim_config(*gliders, seed: int = 1, start: str = START):
    return parse_simulation({"seed": seed, "start_time": start, "gliders": list(gliders) or [glider_spec()]})


def fly(sim, root: Path, hours: float) -> Simulation:
    simulation = Simulation.from_config(sim, root)
    simulation.run(sim.start_time_s + hours * 3600.0, VirtualClock(sim.start_time_s))
    return simulation


def log_paths(root: Path, glider: str = "usf-sam") -> list[Path]:
    return sorted((Path(root) / glider / "logs").glob("*.log"))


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
