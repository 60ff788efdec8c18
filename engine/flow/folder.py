"""A forecast folder: the engine plans on the newest forecast cycles dropped into it, without a restart.

Forecast systems deliver a new cycle every few hours (ADCIRC: fort.64.nc every 6 h)
into a folder (local now; on the dockserver host once the SFTP backend lands).
`ForecastFolder.current()` lists the folder, and when the set of matching files (or
any file's size or modification time) changed since the last look, reads the newest
`max_cycles` of them as one forecast (engine.flow.forecast.Timeline: the newest
issued wins where cycles overlap). A file that cannot be read yet (being written,
broken) leaves the last good forecast in place and is tried again at the next look;
`problem` says why. With nothing readable, `current()` is a `NoForecast`, which the
gate refuses to plan on.

The watcher is also a FlowField (its `velocity` is the current forecast's), so any
code holding the configured flow keeps working; the cycle asks `current_field(flow)`
once per plan, so one plan uses one forecast from start to end.
"""
from __future__ import annotations

import logging
import threading
from pathlib import Path
from typing import Callable

import numpy as np

from engine.flow.analytic import broadcast_points
from engine.flow.base import FlowSample, FlowStatus
from engine.flow.forecast import ForecastError

log = logging.getLogger("genios.flow")


class NoForecast:
    """No forecast can be read: every value is NO_DATA, and `problem` says why."""

    forecast = None

    def __init__(self, problem: str):
        self.problem = problem

    def velocity(self, lat, lon, t) -> FlowSample:
        lat, _, _ = broadcast_points(lat, lon, t)
        nan = np.full(lat.shape, np.nan)
        return FlowSample(nan, nan.copy(), np.full(lat.shape, FlowStatus.NO_DATA, dtype=np.int8))


class ForecastFolder:
    """Watches `folder` for files matching `pattern`; `read(paths)` turns files into a field."""

    def __init__(self, folder: Path, pattern: str, read: Callable, *, max_cycles: int = 4):
        self.folder = Path(folder)
        self.pattern = pattern
        self.max_cycles = max(1, int(max_cycles))
        self._read = read
        self._lock = threading.Lock()
        self._seen: tuple | None = None
        self._field = NoForecast(f"no file matching {pattern} in {self.folder} yet")
        self.problem: str | None = None

    @property
    def forecast(self):
        return self.current().forecast

    def velocity(self, lat, lon, t) -> FlowSample:
        return self.current().velocity(lat, lon, t)

    def _listing(self) -> tuple:
        try:
            found = [p for p in self.folder.glob(self.pattern) if p.is_file()]
            stats = [(p, p.stat()) for p in found]
        except OSError as exc:
            return (("error", str(exc)),)
        stats.sort(key=lambda ps: (ps[1].st_mtime, ps[0].name))
        return tuple((str(p), s.st_size, s.st_mtime_ns) for p, s in stats[-self.max_cycles:])

    def current(self):
        """The newest readable forecast in the folder (NoForecast when there is none)."""
        with self._lock:
            listing = self._listing()
            if listing == self._seen:
                return self._field
            self._seen = listing
            if listing and listing[0][0] == "error":
                self.problem = f"cannot list the forecast folder {self.folder}: {listing[0][1]}"
            elif not listing:
                self.problem = f"no file matching {self.pattern} in {self.folder}"
            else:
                paths = [Path(name) for name, _, _ in listing]
                try:
                    field = self._read(paths)
                except ForecastError as exc:
                    self.problem = str(exc)
                    self._seen = None   # look again next time: the file may still be being written
                else:
                    # the old field is not closed here: a plan may still be reading it (its
                    # files close when it is dropped)
                    self._field, self.problem = field, None
                    log.info("forecast folder %s: now %s", self.folder, field.forecast.source)
                    return self._field
            if isinstance(self._field, NoForecast):
                self._field = NoForecast(self.problem)
            else:
                log.warning("forecast folder %s: %s (still using %s)", self.folder, self.problem,
                            self._field.forecast.source)
            return self._field
