"""The one interface every current source speaks: analytic fields, ADCIRC, HF radar, GliADCIRC.

A flow field answers "what is the depth-averaged current here, then?" for many
points at once. Positions are decimal degrees, times are UTC. Where it has no
answer it says why in `status` (and returns NaN), never a silent zero.
"""
from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime
from enum import IntEnum
from typing import Protocol, runtime_checkable

import numpy as np


# The fastest depth-averaged current a glider can meet (the Gulf Stream's core is about 2 m/s): a
# configured current beyond it is a typo, never an ocean.
MAX_CURRENT_MPS = 3.0


class FlowStatus(IntEnum):
    OK = 0
    OUTSIDE = 1   # outside the field's domain (off the mesh, outside the grid)
    NO_DATA = 2   # inside, but no value (dry node, masked cell, a hole between forecast records)
    OUT_OF_TIME = 3  # before or after the span the forecast is valid for (its `forecast` says which)


def status_name(status) -> str:
    """"ok", "outside", "no_data", "out_of_time": the words of JSON output."""
    return FlowStatus(int(status)).name.lower()


@dataclass(frozen=True)
class FlowSample:
    """East (u) and north (v) velocity in m/s and a FlowStatus per point; NaN where not OK.

    `forecast` (an engine.flow.forecast.Forecast) says which forecast the values came
    from, for fields read from forecast files; None for analytic fields.
    """

    u: np.ndarray
    v: np.ndarray
    status: np.ndarray  # int8 array of FlowStatus values
    forecast: object = None

    @property
    def ok(self) -> np.ndarray:
        return self.status == FlowStatus.OK


def to_epoch_s(t) -> np.ndarray:
    """UTC datetimes (aware), numpy datetime64 or POSIX seconds -> float POSIX seconds."""
    if isinstance(t, datetime):
        if t.tzinfo is None:
            raise ValueError("naive datetime: GENIoS times are timezone-aware UTC")
        return np.asarray(t.timestamp(), dtype=float)
    arr = np.asarray(t)
    if arr.dtype.kind == "M":
        return arr.astype("datetime64[ns]").astype("int64") / 1e9
    if arr.dtype == object:
        return np.array([to_epoch_s(x) for x in arr.ravel()], dtype=float).reshape(arr.shape)
    return arr.astype(float)


@runtime_checkable
class FlowField(Protocol):
    """velocity(lat, lon, t) broadcasts its arguments; t is POSIX seconds (use to_epoch_s)."""

    def velocity(self, lat, lon, t) -> FlowSample: ...
