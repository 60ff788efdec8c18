"""The simulated glider and the real engine on one virtual clock, with faults a pilot is called for.

Like engine/simulate/virtual.py: gsim (its public surface only: `SimulatedGlider`, `advance`,
`next_event_time_s`, its `surfacings`) writes real-format dialog logs into a dockserver
folder and the real engine polls it. Between the two, `FaultyLink` post-processes the
dockserver tree the way the faults would show on a real one:

- a lost call (`silent`): a surfacing whose Iridium call never reached the dockserver:
  its log never appears in logs/, and the glider cannot take anything from to-glider;
- an abort (`abort_at_s`): from that moment on, the glider's dialogs report it in their
  ABORT HISTORY lines (total since reset 1, its cause, details, time, segment, mission),
  as a real glider does until it is reset.

Only bytes the engine has not read yet are rewritten, so its incremental reading is
not disturbed. The clock steps on the engine's poll grid and never jumps more than
`max_step_s`, so alerts due while the glider is underwater come out on time.
"""
from __future__ import annotations

import math
import shutil
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

from engine.flow.base import from_epoch_s
from engine.run.loop import Engine
from engine.slocum.dialog import connection_start_from_name

ABORT_CAUSE = "MS_ABORT_OVERDEPTH"


@dataclass
class FaultyLink:
    dockserver: Path
    glider: str
    silent: list[tuple[float, float]] = field(default_factory=list)   # (from_s, to_s) of lost calls
    abort_at_s: float | None = None
    lost: list[str] = field(default_factory=list)          # log files that never reached the dockserver
    _sizes: dict[str, int] = field(default_factory=dict)
    _hidden: list[Path] = field(default_factory=list)

    @property
    def logs(self) -> Path:
        return self.dockserver / self.glider / "logs"

    def is_silent(self, t0: float, t1: float) -> bool:
        return any(a < t1 and t0 < b for a, b in self.silent)

    def before_advance(self, t0: float, t1: float) -> None:
        """A glider whose call does not get through takes nothing from to-glider."""
        if not self.is_silent(t0, t1):
            return
        aside = self.dockserver / f".{self.glider}-to-glider-unreachable"
        aside.mkdir(exist_ok=True)
        for f in sorted((self.dockserver / self.glider / "to-glider").iterdir()):
            target = aside / f.name
            f.replace(target)
            self._hidden.append(target)

    def after_advance(self, events) -> None:
        for e in events:
            if e.kind == "connected" and self.is_silent(e.time_s, e.time_s + 1e-6):
                self.lost.append(e.detail)
        for target in self._hidden:
            target.replace(self.dockserver / self.glider / "to-glider" / target.name)
        self._hidden.clear()
        lost_dir = self.dockserver / f".{self.glider}-lost-calls"
        for name in self.lost:
            path = self.logs / name
            if path.exists():
                lost_dir.mkdir(exist_ok=True)
                with open(lost_dir / name, "ab") as out, open(path, "rb") as f:
                    shutil.copyfileobj(f, out)
                path.unlink()
        if self.abort_at_s is not None:
            for path in sorted(self.logs.iterdir()):
                self._report_abort(path)

    def _report_abort(self, path: Path) -> None:
        data = path.read_bytes()
        seen = self._sizes.get(path.name, 0)
        new = data[seen:]
        if new and self._written_after_abort(path.name):
            when = datetime.fromtimestamp(self.abort_at_s, tz=timezone.utc)
            block = "\r\n".join([
                "ABORT HISTORY: total since reset: 1",
                f"ABORT HISTORY: last abort cause: {ABORT_CAUSE}",
                "ABORT HISTORY: last abort details: behavior abend: overdepth(m) 33.2 > 32",
                f"ABORT HISTORY: last abort time: {when:%Y-%m-%dT%H:%M:%S}",
                f"ABORT HISTORY: last abort segment: {self.glider}-2023-069-0-3 (0001.0003)",
                "ABORT HISTORY: last abort mission: GENIOS.MI",
            ]).encode()
            new = new.replace(b"ABORT HISTORY: total since reset: 0", block)
            data = data[:seen] + new
            path.write_bytes(data)
        self._sizes[path.name] = len(data)

    def _written_after_abort(self, name: str) -> bool:
        return connection_start_from_name(name).timestamp() >= self.abort_at_s


def fly(config, glider, link: FaultyLink, hours: float, *, max_step_s: float = 60.0, on_step=None) -> Engine:
    """Fly `hours` from the simulation's start; returns the engine (open: the caller closes it)."""
    start = config.simulation.start_time_s
    end = start + hours * 3600.0
    now = [start]
    engine = Engine(config, clock=lambda: from_epoch_s(now[0])).open()
    try:
        poll = config.poll_interval_s
        t, last = start, start
        while t <= end:
            now[0] = t
            link.before_advance(last, t)
            link.after_advance(glider.advance(t))
            engine.run_once()
            if on_step is not None:
                on_step(t, engine)
            last = t
            quiet_until = glider.next_event_time_s()
            step = poll if quiet_until <= t + poll else math.ceil((quiet_until - t) / poll) * poll
            t += min(step, max_step_s)
    except BaseException:
        engine.close()
        raise
    return engine
