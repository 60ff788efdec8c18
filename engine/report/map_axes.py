"""A longitude/latitude map a pilot can measure on: true shape, a scale bar, north up.

A degree of longitude is cos(latitude) of a degree of latitude, so the axes' aspect
is 1/cos(mid-latitude): a kilometre east is as long on the page as a kilometre north.
"""
from __future__ import annotations

import math

import numpy as np
from matplotlib.ticker import Formatter, MaxNLocator

from engine.geo import M_PER_DEG_LAT, destination

NICE_KM = (0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500)
MIN_SPAN_M = 2000.0       # a map of one fix still shows 2 km around it
LON_TICKS, LAT_TICKS = 6, 8


def lon_label(lon: float, decimals: int = 2) -> str:
    lon = (lon + 180.0) % 360.0 - 180.0
    return f"{abs(lon):.{decimals}f}°{'W' if lon < 0 else 'E'}"


def lat_label(lat: float, decimals: int = 2) -> str:
    return f"{abs(lat):.{decimals}f}°{'S' if lat < 0 else 'N'}"


class DegreeFormatter(Formatter):
    """Tick labels in degrees with N/S or E/W, with as many decimals as the ticks' spacing needs (2 at least)."""

    def __init__(self, label):
        self.label = label
        self.decimals = 2

    def set_locs(self, locs):
        super().set_locs(locs)
        self.decimals = 2
        while self.decimals < 6 and any(abs(round(x, self.decimals) - x) > 1e-9 for x in locs):
            self.decimals += 1

    def __call__(self, x, pos=None):
        return self.label(x, self.decimals)


def map_shape(lats, lons) -> float:
    """Width over height of the points' extent, in metres (1 for a single point)."""
    lats, lons = np.asarray(lats, dtype=float), np.asarray(lons, dtype=float)
    cos_lat = max(math.cos(math.radians(float(np.nanmean(lats)))), 0.05)
    height = max(float(np.nanmax(lats) - np.nanmin(lats)) * M_PER_DEG_LAT, MIN_SPAN_M)
    width = max(float(np.nanmax(lons) - np.nanmin(lons)) * M_PER_DEG_LAT * cos_lat, MIN_SPAN_M)
    return width / height


def setup_map(ax, lats, lons, *, margin: float = 0.08) -> float:
    """Fit the axes around the points in true shape; returns the mid-latitude.

    The limits widen in one direction until the map has the axes box's shape, so
    the map fills its box (more sea around a long thin track, never a squashed map).
    """
    lats, lons = np.asarray(lats, dtype=float), np.asarray(lons, dtype=float)
    lat0 = float((np.nanmin(lats) + np.nanmax(lats)) / 2)
    lon0 = float((np.nanmin(lons) + np.nanmax(lons)) / 2)
    cos_lat = max(math.cos(math.radians(lat0)), 0.05)
    half_lat = max((np.nanmax(lats) - np.nanmin(lats)) / 2, MIN_SPAN_M / 2 / M_PER_DEG_LAT) * (1 + 2 * margin)
    half_lon = max((np.nanmax(lons) - np.nanmin(lons)) / 2,
                   MIN_SPAN_M / 2 / M_PER_DEG_LAT / cos_lat) * (1 + 2 * margin)
    box = ax.get_position()
    width_px, height_px = ax.figure.get_size_inches() * ax.figure.dpi
    box_ratio = (box.width * width_px) / (box.height * height_px)
    if half_lon * cos_lat / half_lat < box_ratio:
        half_lon = half_lat * box_ratio / cos_lat
    else:
        half_lat = half_lon * cos_lat / box_ratio
    ax.set_xlim(lon0 - half_lon, lon0 + half_lon)
    ax.set_ylim(lat0 - half_lat, lat0 + half_lat)
    ax.set_aspect(1.0 / cos_lat, adjustable="box", anchor="N")
    ax.xaxis.set_major_formatter(DegreeFormatter(lon_label))
    ax.yaxis.set_major_formatter(DegreeFormatter(lat_label))
    ax.xaxis.set_major_locator(MaxNLocator(LON_TICKS))
    ax.yaxis.set_major_locator(MaxNLocator(LAT_TICKS))
    ax.grid(True, color="#dddddd", linewidth=0.6, zorder=0)
    return lat0


def circle(lat: float, lon: float, radius_m: float, n: int = 72) -> tuple[np.ndarray, np.ndarray]:
    """(lats, lons) of a circle of `radius_m` around a point."""
    lats, lons = destination(lat, lon, np.linspace(0.0, 360.0, n), radius_m)
    return np.asarray(lats), np.asarray(lons)


def scale_bar(ax, lat0: float) -> None:
    """A bar of a round number of kilometres, about a fifth of the map's width, lower left."""
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    m_per_deg_lon = M_PER_DEG_LAT * math.cos(math.radians(lat0))
    width_km = (x1 - x0) * m_per_deg_lon / 1000.0
    km = max([k for k in NICE_KM if k <= width_km / 5] or [NICE_KM[0]])
    length_deg = km * 1000.0 / m_per_deg_lon
    x, y = x0 + 0.04 * (x1 - x0), y0 + 0.04 * (y1 - y0)
    ax.plot([x, x + length_deg], [y, y], color="black", linewidth=4, solid_capstyle="butt", zorder=20)
    ax.text(x + length_deg / 2, y + 0.012 * (y1 - y0), f"{km:g} km", ha="center", va="bottom", fontsize=10,
            zorder=20)


def north_arrow(ax) -> None:
    """North is up (the latitude axis): an arrow and an N in the upper right corner."""
    ax.annotate("", xy=(0.96, 0.97), xytext=(0.96, 0.89), xycoords="axes fraction",
                arrowprops=dict(arrowstyle="-|>", color="black", linewidth=1.5), zorder=20)
    ax.text(0.96, 0.86, "N", transform=ax.transAxes, ha="center", va="top", fontsize=12, fontweight="bold",
            zorder=20)
