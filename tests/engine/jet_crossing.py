"""config/bench-jet-crossing.yaml cut down for `genios route` tests: 80 km from start to target across a jet."""
from __future__ import annotations

from pathlib import Path

import yaml

from engine.geo import destination
from tests_paths import CONFIG_DIR

CENTRE = (32.0, -65.0)   # the jet's centre, halfway from start to target


def at(bearing: float, km: float) -> list[float]:
    """The [lat, lon] `km` from the centre toward `bearing`, as a config file would say it."""
    lat, lon = destination(*CENTRE, bearing, km * 1000.0)
    return [round(float(lat), 5), round(float(lon), 5)]


def jet_crossing_config(tmp_path: Path, mission: dict, *, flow: dict | None = None, half_height_km: float) -> Path:
    """The file with the start 40 km west of the centre and the target 40 km east, `mission` merged into
    its mission; `flow` the glider's and the simulated ocean (else the file's, its jet 10 km wide); the
    operating area 50 km east and west of the centre and `half_height_km` north and south."""
    raw = yaml.safe_load((CONFIG_DIR / "bench-jet-crossing.yaml").read_text())
    g = raw["gliders"][0]
    raw["state_dir"] = str(tmp_path / "state")
    g["dockserver"]["path"] = str(tmp_path / "dockserver")
    g["mission"].update(target=at(90, 40), **mission)
    if flow is None:
        g["flow"]["fields"][1]["width_m"] = 10000
    else:
        g["flow"] = flow
    south, north = at(180, half_height_km)[0], at(0, half_height_km)[0]
    east, west = at(90, 50)[1], at(270, 50)[1]
    g["safety"]["operating_area"] = [[south, west], [north, west], [north, east], [south, east]]
    raw["simulation"]["gliders"][0].update(start=at(270, 40), flow=g["flow"])
    path = tmp_path / "genios.yaml"
    path.write_text(yaml.safe_dump(raw))
    return path
