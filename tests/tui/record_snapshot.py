"""Record the engine snapshot the TUI's screen snapshots are drawn from (run by hand, output committed).

    .venv/bin/python tests/tui/record_snapshot.py

Flies 30 h of the Gray's Reef virtual mooring (config/sim-grays-reef-mooring.yaml) with the
real engine on a virtual clock (engine.simulate.virtual), then builds the control socket's snapshot
from its journal as a running engine would send it (engine.control.snapshot). The screen
snapshots must not move whenever the planner or the simulator is tuned, so they are drawn
from this recording; tests/tui/test_snapshot_format.py checks that a snapshot built now has
the same shape, so the recording cannot drift from what the engine sends.
"""
from __future__ import annotations

import dataclasses
import json
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from engine.config import load_config  # noqa: E402
from engine.control.snapshot import build_snapshot  # noqa: E402
from engine.flow.base import from_epoch_s  # noqa: E402
from engine.simulate.virtual import prepare, simulate  # noqa: E402

HOURS = 30.0
OUT = Path(__file__).parent / "data" / "grays_reef_snapshot.json"


def main() -> None:
    config = load_config(ROOT / "config" / "sim-grays-reef-mooring.yaml")
    # the twin: the screen snapshots must not move when the simulated glider's imperfections are tuned
    config = dataclasses.replace(config, simulation=config.simulation.twin())
    with tempfile.TemporaryDirectory() as tmp:
        simulate(config, HOURS, Path(tmp))
        cfg = prepare(config, Path(tmp))
        now = from_epoch_s(config.simulation.start_time_s + HOURS * 3600.0)
        snapshot = build_snapshot(cfg, now=now, clock_rate=240.0, engine_pid=4242, last_event_id=0)
    # As the running engine sends it: it holds the glider and has just cycled.
    snapshot["running"] = True
    snapshot["journal"] = "/srv/genios/state/journal.sqlite"
    for g in snapshot["gliders"]:
        g.update(engine_running=True, engine_pid=4242, health="ok", last_cycle=snapshot["time"])
    OUT.write_text(json.dumps(snapshot, indent=1, sort_keys=True) + "\n")
    print(f"{OUT}: {len(snapshot['gliders'][0]['surfacings'])} surfacings")


if __name__ == "__main__":
    main()
