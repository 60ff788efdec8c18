"""The Gray's Reef mooring in analytic oceans, for the flow comparison's tests (an importable module).

The shipped config flies on the demo ADCIRC file; these tests want oceans they can
sample themselves in a line and that need no forecast file: the shelf flow the
mooring used to forecast (an M2 ellipse across the shelf plus 0.1 m/s toward 30
degrees), and the same with a faster current added.
"""
from __future__ import annotations

from pathlib import Path

import yaml

from tests_paths import CONFIG_DIR

SHELF_TIDE = {"type": "tide", "major_mps": 0.2, "minor_mps": -0.05, "major_axis_deg": 300,
              "epoch": "2023-03-10T00:00:00Z", "reference": [31.40, -80.87],
              "amplitude_gradient_per_km": [-0.00433, 0.0025]}
SHELF = {"type": "sum", "fields": [SHELF_TIDE, {"type": "uniform", "speed_mps": 0.10, "toward_deg": 30}]}


def mooring_config(tmp: Path, forecast: dict, truth: dict | None = None, name: str = "mooring", *,
                   twin: bool = False) -> Path:
    """The shipped mooring config with the engine's `flow:` = `forecast` and the true ocean = `truth`
    (no `simulation:` when None: a config to judge a flown journal with), its folders in `tmp`;
    `twin`: the simulated glider without its imperfections, the engine model's exact twin."""
    c = yaml.safe_load((CONFIG_DIR / "sim-grays-reef-mooring.yaml").read_text())
    c["gliders"][0]["flow"] = forecast
    if truth is None:
        c.pop("simulation")
    else:
        c["simulation"]["gliders"][0]["flow"] = truth
        if twin:
            c["simulation"]["gliders"][0].pop("imperfections", None)
    c["state_dir"] = str(tmp / "state")
    c["gliders"][0]["dockserver"] = {"path": str(tmp / "ds")}
    path = tmp / f"{name}.yaml"
    path.write_text(yaml.safe_dump(c, sort_keys=False))
    return path


def with_current(speed_mps: float, toward_deg: float = 30) -> dict:
    """The shelf flow plus a uniform current."""
    return {"type": "sum", "fields": [SHELF, {"type": "uniform", "speed_mps": speed_mps, "toward_deg": toward_deg}]}


def mooring_in_a_faster_current(tmp: Path, speed_mps: float, toward_deg: float = 30) -> Path:
    """The mooring with `speed_mps` toward `toward_deg` added to its shelf flow, forecast and truth alike."""
    fast = with_current(speed_mps, toward_deg)
    return mooring_config(tmp, fast, fast, "fast")
