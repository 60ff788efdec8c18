"""The shelf off Gray's Reef the shipped simulated missions fly over, as the wrong-forecast tests rebuild it.

The true ocean: an M2 tide (0.2 m/s, growing toward the coast) plus a steady 0.1 m/s residual toward
30 deg. `on_the_shelf` flies a shipped mission (`config/sim-grays-reef-<mission>.yaml`) over a true
ocean, the engine planning on GliADCIRC over a forecast: the one way these tests set a wrong forecast.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

CONFIG_DIR = Path(__file__).resolve().parents[2] / "config"     # (also read by the sweep, a script)

TIDE = {"type": "tide", "major_mps": 0.2, "minor_mps": -0.05, "major_axis_deg": 300,
        "epoch": "2023-03-10T00:00:00Z", "reference": [31.40, -80.87], "amplitude_gradient_per_km": [-0.00433, 0.0025]}
RESIDUAL = {"type": "uniform", "speed_mps": 0.10, "toward_deg": 30}
TRUTH = {"type": "sum", "fields": [TIDE, RESIDUAL]}
TIDE_4X = {**TIDE, "major_mps": 0.8, "minor_mps": -0.2}     # the forecast's tide four times the truth's
SHORT_LINE = ((31.3000, -80.1333), (31.2333, -80.0667))     # the shipped line's first half, 9.7 km


def on_the_shelf(mission: str, forecast: dict | None, *, truth: dict = TRUTH, targets=None,
                 imperfections=None):
    """The shipped `mission` ("line", "mooring") over the true ocean `truth` (a flow spec), the engine on
    GliADCIRC over `forecast` (a flow spec; None: the truth itself), its targets replaced by `targets`
    and the simulated glider's imperfections by `imperfections` when given."""
    from engine.config import load_config
    from engine.flow.spec import flow_from_spec

    config = load_config(CONFIG_DIR / f"sim-grays-reef-{mission}.yaml")
    ocean = flow_from_spec(truth)
    sim = config.simulation
    sim = dataclasses.replace(sim, gliders=tuple(dataclasses.replace(
        g, flow=ocean, **({} if imperfections is None else {"imperfections": imperfections})) for g in sim.gliders))
    spec = {"type": "gliadcirc", "model": forecast or truth}

    def engine_side(g):
        mission_ = g.mission if targets is None else dataclasses.replace(g.mission, targets=tuple(targets))
        return dataclasses.replace(g, flow_spec=spec, flow=flow_from_spec(spec), mission=mission_)

    return dataclasses.replace(config, simulation=sim, gliders=tuple(engine_side(g) for g in config.gliders))
