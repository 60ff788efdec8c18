"""Where the route tests fly: open sea about 32 N 65 W, points by bearing and range, and a jet across it."""
from __future__ import annotations

from engine.flow.spec import flow_from_spec
from engine.geo import destination
from engine.gplan.model import GliderModel

GLIDER = GliderModel(speed_mps=0.3)
CENTRE = (32.0, -65.0)


def at(bearing: float, km: float, origin=CENTRE) -> tuple[float, float]:
    """The (lat, lon) `km` from `origin` toward `bearing` (degrees true)."""
    lat, lon = destination(*origin, bearing, km * 1000.0)
    return float(lat), float(lon)


def jet_flow(peak=0.2, width_m=10_000, tide=True):
    """A northward Gaussian jet through the centre, in a tide unless `tide` is False."""
    jet = {"type": "jet", "center": list(CENTRE), "toward_deg": 0, "peak_mps": peak, "width_m": width_m,
           "profile": "gaussian"}
    if not tide:
        return flow_from_spec(jet)
    return flow_from_spec({"type": "sum", "fields": [
        {"type": "tide", "major_mps": 0.2, "minor_mps": 0.15, "major_axis_deg": 0, "epoch": 0}, jet]})
