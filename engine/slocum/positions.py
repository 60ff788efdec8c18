"""Positions as Slocum writes them: signed DDMM.MMMM latitude, DDDMM.MMMM longitude.

Inside GENIoS every position is signed decimal degrees; DDMM exists only at the
boundary with Slocum files. The sign carries the hemisphere (`-8008.0` is 80 deg
08' W, whatever letter follows it) and longitudes are not zero-padded (`228.117`
is 2 deg 28.117' E).
"""
from __future__ import annotations

import math


class PositionError(ValueError):
    """A DDMM value that cannot be a position (minutes >= 60, out of range, not finite)."""


def ddmm_to_deg(ddmm: float, *, limit: float = 180.0) -> float:
    """Signed DDMM.MMM -> signed decimal degrees.

    Raises PositionError for NaN/inf, minutes >= 60 or |degrees| > limit
    (use limit=90 for latitudes).
    """
    if not math.isfinite(ddmm):
        raise PositionError(f"position {ddmm!r} is not a finite number")
    magnitude = abs(ddmm)
    degrees = math.floor(magnitude / 100.0)
    minutes = magnitude - degrees * 100.0
    if minutes >= 60.0:
        raise PositionError(f"position {ddmm!r} has {minutes:.4f} minutes (must be < 60)")
    value = degrees + minutes / 60.0
    if value > limit:
        raise PositionError(f"position {ddmm!r} is {value:.4f} degrees (limit {limit:g})")
    return math.copysign(value, ddmm) if value else 0.0


def deg_to_ddmm(deg: float) -> float:
    """Signed decimal degrees -> signed DDMM.MMM as a float (minutes always < 60)."""
    if not math.isfinite(deg):
        raise PositionError(f"position {deg!r} is not a finite number")
    magnitude = abs(deg)
    degrees = math.floor(magnitude)
    minutes = (magnitude - degrees) * 60.0
    ddmm = degrees * 100.0 + minutes
    if ddmm - degrees * 100.0 >= 60.0:  # float rounding just below a whole degree
        ddmm = (degrees + 1) * 100.0
    return math.copysign(ddmm, deg) if magnitude else 0.0


def format_ddmm(deg: float, decimals: int = 4) -> str:
    """Signed decimal degrees -> the DDMM text Slocum writes, e.g. -80.1333 -> '-8007.9980'.

    Rounds first, then carries, in integer arithmetic: 44.9999999 prints as
    '4500.0000', never '4460.0000'.
    """
    if not math.isfinite(deg):
        raise PositionError(f"position {deg!r} is not a finite number")
    scale = 10**decimals
    units = round(abs(deg) * 60 * scale)  # whole 1/scale-minutes
    degrees, rest = divmod(units, 60 * scale)
    minutes, fraction = divmod(rest, scale)
    sign = "-" if deg < 0 and units else ""
    whole = degrees * 100 + minutes
    if decimals == 0:
        return f"{sign}{whole}"
    return f"{sign}{whole}.{fraction:0{decimals}d}"


def parse_ddmm_text(text: str, *, limit: float = 180.0) -> float:
    """DDMM text from a Slocum file -> decimal degrees; PositionError names the text."""
    try:
        if "_" in text or not text.isascii():  # float() takes '44_39.3' and other scripts' digits
            raise ValueError(text)
        value = float(text)
    except ValueError:
        raise PositionError(f"{text!r} is not a DDMM number") from None
    return ddmm_to_deg(value, limit=limit)
