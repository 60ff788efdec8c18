"""A flow field seen in a local frame's metres: what the glider's motion is integrated through.

The planner samples its forecast here, the simulator its true ocean. Where the
field has no value (outside it, no data, or a value that is not a number although
its source calls it OK) the flow counts as zero and the status says why, so the
caller can tell the pilot (gplan) or report a setup error (gsim).
"""
from __future__ import annotations

import numpy as np

from engine.flow.base import FlowField, FlowStatus
from engine.geo import LocalFrame, wrap_lon_deg

_OK, _NO_DATA = int(FlowStatus.OK), int(FlowStatus.NO_DATA)   # read once: the planner samples here per sub-step


class FlowInFrame:
    """(u, v) m/s and statuses at frame metres (x east, y north) and POSIX times. `flow` None: still water."""

    def __init__(self, flow: FlowField | None, frame: LocalFrame):
        self.flow = flow
        self.frame = frame
        self.lat0, self.lon0 = frame.lat0, frame.lon0
        # the frame is linear in x and y: read its scale once
        self.deg_per_m_lat = 1.0 / frame.m_per_deg_lat
        self.deg_per_m_lon = 1.0 / frame.m_per_deg_lon

    def sample(self, x, y, t):
        """(u, v, status) arrays broadcast over x, y, t; u = v = 0 where status is not OK."""
        if self.flow is None:
            shape = np.broadcast(np.asarray(x), np.asarray(y), np.asarray(t)).shape
            zero = np.zeros(shape)
            return zero, zero, np.zeros(shape, dtype=np.int8)
        s = self.flow.velocity(self.lat0 + np.asarray(y) * self.deg_per_m_lat,
                               wrap_lon_deg(self.lon0 + np.asarray(x) * self.deg_per_m_lon), t)
        u, v, status = np.asarray(s.u, dtype=float), np.asarray(s.v, dtype=float), np.asarray(s.status)
        # a value the source calls OK but is not a number would turn every position into NaN: no data
        finite = np.isfinite(u) & np.isfinite(v)
        if not finite.all():
            status = np.where(~finite & (status == _OK), _NO_DATA, status).astype(np.int8)
        if status.any():
            bad = status != _OK
            return np.where(bad, 0.0, u), np.where(bad, 0.0, v), status
        return u, v, status
