"""A simulated mission flown live: gsim's gliders beside a running engine, on the wall clock.

`genios engine run` (and so `genios tui`, `make run`) with a configuration that has a
`simulation:` section flies its simulated gliders in a thread beside the engine, in a
dockserver tree of the state folder (`<state_dir>/dockserver`, as `genios simulate`
keeps its own in its work folder):
simulated time runs `simulation.speedup` times faster than the wall, and the engine's
clock IS that simulated clock, so fix ages, plan ages and the safety rules' limits
mean what they mean in the field. The gliders write their dialog logs into each
engine glider's dockserver folder and take goto files out of its to-glider, so the
engine sees exactly what it would see at sea (the same LocalDockserver, the same
cycle). When a glider calls in, the engine is asked to poll at once, as a pilot
would press `r`: at 240x a surfacing lasts three wall seconds.

A stopped engine ends its simulation (the glider's state lives in this process).
Started again on the same state folder, the simulation is a new deployment from the
configured start position, its clock starting after the last one's last cycle, so
the journal's history stays in order and no log name is reused.
"""
from __future__ import annotations

import dataclasses
import logging
import threading
from datetime import datetime
from pathlib import Path

from engine.config import GeniosConfig
from engine.flow.base import from_epoch_s
from engine.journal.heartbeat import health_path, read_health
from engine.utc import parse_utc

log = logging.getLogger("genios.engine")

# The simulated glider's events that put new bytes on the dockserver: the engine polls at once.
POLL_ON = ("connected", "dialog", "file_received")
REDEPLOY_GAP_S = 3600.0      # a restarted simulation starts this long after the last cycle before it
MAX_WAIT_S = 1.0             # the simulation thread looks at its stop flag at least this often


class LiveSimulation:
    def __init__(self, config: GeniosConfig):
        from engine.gsim.clock import WallClock
        from engine.gsim.glider import Simulation

        sim = config.simulation
        simulated = {g.name for g in sim.gliders}
        # The simulated world belongs to the state folder (as `genios simulate` keeps it in its work
        # folder): another --state-dir is another deployment, never sharing a dockserver tree.
        self.dockserver_root = Path(config.state_dir) / "dockserver"
        self.config = dataclasses.replace(config, gliders=tuple(
            dataclasses.replace(g, dockserver=dataclasses.replace(g.dockserver, path=self.dockserver_root))
            if g.name in simulated else g for g in config.gliders))
        config = self.config
        start_s = _start_s(config)
        self.speedup = float(sim.speedup)
        self.clock = WallClock(start_s, self.speedup)
        flown = {g.name for g in config.gliders}
        for name in sorted(simulated - flown):
            log.warning("simulation: %s is simulated but not navigated by this engine (not in gliders:)", name)
        part = dataclasses.replace(sim, gliders=tuple(g for g in sim.gliders if g.name in flown),
                                   start_time=from_epoch_s(start_s))
        self.simulations = [Simulation.from_config(part, self.dockserver_root)] if part.gliders else []
        self.started_at = from_epoch_s(start_s)
        self._thread: threading.Thread | None = None

    def now(self) -> datetime:
        """The engine's clock: simulated time."""
        return from_epoch_s(self.clock.now_s())

    def start(self, engine, stop: threading.Event) -> None:
        names = ", ".join(g.name for s in self.simulations for g in s.gliders)
        log.info("simulation: flying %s live at %gx from %s", names, self.speedup, self.started_at.isoformat())
        self._thread = threading.Thread(target=self._run, args=(engine, stop), name="simulation", daemon=True)
        self._thread.start()

    def join(self) -> None:
        if self._thread is not None:
            self._thread.join(timeout=10)

    def _run(self, engine, stop: threading.Event) -> None:
        try:
            while not stop.is_set():
                due = min((s.next_event_time_s() for s in self.simulations), default=float("inf"))
                ahead_s = (due - self.clock.now_s()) / self.speedup
                if ahead_s > 0:
                    stop.wait(min(ahead_s, MAX_WAIT_S))
                    continue
                for simulation in self.simulations:
                    events = simulation.advance(due)
                    for name in sorted({e.glider for e in events if e.kind in POLL_ON}):
                        engine.submit("poll", name)
        except Exception:  # noqa: BLE001 - a simulator bug stops the simulation, never the engine
            log.exception("simulation: stopped by an error; the engine runs on")


def _start_s(config: GeniosConfig) -> float:
    """The configured start, or (a restart) just after the last cycle a previous run recorded."""
    start_s = config.simulation.start_time_s
    for g in config.gliders:
        beat = (read_health(health_path(config.state_dir, g.name)) or {}).get("time")
        try:
            last_s = parse_utc(beat).timestamp() if beat else None
        except ValueError:
            last_s = None
        if last_s is not None and last_s + REDEPLOY_GAP_S > start_s:
            start_s = last_s + REDEPLOY_GAP_S
    return start_s
