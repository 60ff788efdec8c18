"""Helpers for the simulator tests: small configurations built as the YAML would be."""
from __future__ import annotations

import copy
from pathlib import Path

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
