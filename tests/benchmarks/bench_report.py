"""How long a report takes, and what redrawing it while flying costs the engine.

1. `write_report` for ten simulated days of the Gray's Reef mooring (57 surfacings, 57
   plans; the journal `genios simulate --hours 240` writes): wall seconds, median of 3,
   in a warm process. Baseline, same run: reading that journal into the report's records
   alone (`read_mission`), i.e. what the drawing adds. Target < 10 s (a pilot waits for
   it; the progress bar shows after half a second).

2. The engine flying with `report: {every_surfacing: true}`: wall seconds of 72
   simulated hours (every cycle of the real engine, the simulated glider included), with
   renders running beside it all the time: the refresher's quiet period is set to zero,
   so it redraws back to back (in the field a surfacing comes every few hours; here one
   comes every few hundred milliseconds: the worst case). The final render that
   Engine.close waits for is not counted. Baseline, same run: the same mission without
   the refresher. The two alternate, twice each, and the fastest of each counts (the
   machine is shared: the minimum is the run least disturbed by others). Beside it the
   CPU seconds of the engine's own process (the cycles, the refresher's thread; not the
   render processes), which other users of the machine do not disturb: target ratio
   <= 1.1. Target: ratio <= 1.25 on this 2-core machine (renders are niced and
   out of the engine's process, so cycles should barely notice).

3. What the engine's main thread pays per event: one call of the refresher's sink
   (marks the glider due), mean over 20,000 calls. Baseline: an empty function as sink.
   Target < 0.1 ms.

    python tests/benchmarks/bench_report.py [--json]
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

from engine.config import ReportConfig, load_config  # noqa: E402
from engine.journal.events import SURFACING, Event  # noqa: E402
from engine.report import live  # noqa: E402
from engine.report.data import read_mission  # noqa: E402
from engine.report.write import write_report  # noqa: E402
from engine.simulate.virtual import simulate  # noqa: E402

MOORING = REPO / "config" / "sim-grays-reef-mooring.yaml"
HOURS = 240
FLYING_HOURS = 72
FLYING_ROUNDS = 2
CPU_TARGET_RATIO = 1.1
REPORT_TARGET_S = 10.0
FLYING_TARGET_RATIO = 1.25
SINK_TARGET_MS = 0.1
SINK_CALLS = 20_000


def report_time(tmp: Path) -> dict:
    config = load_config(MOORING)
    simulate(config, HOURS, tmp / "sim")
    config = load_config(MOORING, state_dir=tmp / "sim" / "state")
    glider = config.gliders[0]
    write_report(config.journal_path, config, glider, tmp / "warm")        # imports, font cache
    walls, reads = [], []
    for i in range(3):
        t0 = time.perf_counter()
        write_report(config.journal_path, config, glider, tmp / f"out{i}")
        walls.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        mission = read_mission(config.journal_path, glider)
        reads.append(time.perf_counter() - t0)
    wall, read = statistics.median(walls), statistics.median(reads)
    return {
        "name": f"write_report: six files for {HOURS} simulated hours of the Gray's Reef mooring "
                f"({len(mission.surfacings)} surfacings), median of 3",
        "value": round(wall, 2), "unit": "s",
        "baseline": {"name": "reading the same journal into the report's records alone", "value": round(read, 3)},
        "ratio": round(wall / read, 1), "target": f"< {REPORT_TARGET_S:g} s",
    }


def flying_cost(tmp: Path) -> dict:
    config = load_config(MOORING)
    closing = []
    original = live.ReportRefresher

    class BackToBack(original):
        """The engine's refresher, redrawing as soon as anything happened (no quiet period)."""

        def __init__(self, config):
            super().__init__(config, quiet_s=0.0)

        def close(self, *args, **kwargs):
            renders, t0 = self.attempts + (self._process is not None), time.perf_counter()
            super().close(*args, **kwargs)
            closing.append((time.perf_counter() - t0, renders))

    reported = dataclasses.replace(config, report=ReportConfig(every_surfacing=True, out=tmp / "figures"))
    plain_s, reported_s, plain_cpu, reported_cpu = [], [], [], []
    live.ReportRefresher = BackToBack     # what Engine.open imports
    try:
        for i in range(FLYING_ROUNDS):
            t0, c0 = time.perf_counter(), time.process_time()
            simulate(config, FLYING_HOURS, tmp / f"plain{i}")
            plain_s.append(time.perf_counter() - t0)
            plain_cpu.append(time.process_time() - c0)
            t0, c0 = time.perf_counter(), time.process_time()
            simulate(reported, FLYING_HOURS, tmp / f"reported{i}")
            reported_s.append(time.perf_counter() - t0 - closing[-1][0])
            reported_cpu.append(time.process_time() - c0)
    finally:
        live.ReportRefresher = original
    plain, with_report = min(plain_s), min(reported_s)
    renders = min(r for _, r in closing)
    cpu = {
        "name": f"CPU seconds of the engine's own process over the same {FLYING_HOURS} h with renders back to back "
                f"beside it, fewest of {FLYING_ROUNDS}",
        "value": round(min(reported_cpu), 2), "unit": "s",
        "baseline": {"name": "the same without the refresher", "value": round(min(plain_cpu), 2)},
        "ratio": round(min(reported_cpu) / min(plain_cpu), 2), "target": f"ratio <= {CPU_TARGET_RATIO:g}",
    }
    return cpu, {
        "name": f"the engine flying {FLYING_HOURS} simulated hours with report.every_surfacing, renders back to "
                f"back beside it (at least {renders} started in each run), the final render not counted, fastest of "
                f"{FLYING_ROUNDS}",
        "value": round(with_report, 2), "unit": "s",
        "baseline": {"name": f"the same mission without the refresher, fastest of {FLYING_ROUNDS}",
                     "value": round(plain, 2)},
        "ratio": round(with_report / plain, 2), "target": f"ratio <= {FLYING_TARGET_RATIO:g}",
    }


def sink_cost(tmp: Path) -> dict:
    config = load_config(MOORING, state_dir=tmp / "sink-state")
    refresher = live.ReportRefresher(config, quiet_s=3600.0)     # marks due, never draws while we time it
    event = Event(1, SURFACING, "usf-sam", "2023-03-10T04:13:50Z", "surfacing", "surfacing at ...")

    def nothing(_event):
        return None

    def per_call_ms(sink) -> float:
        t0 = time.perf_counter()
        for _ in range(SINK_CALLS):
            sink(event)
        return (time.perf_counter() - t0) / SINK_CALLS * 1000.0

    try:
        ms, base = per_call_ms(refresher), per_call_ms(nothing)
    finally:
        refresher.close(finish_s=0.0)
    return {
        "name": "one event into the refresher's sink, on the engine's main thread", "value": round(ms, 4),
        "unit": "ms", "baseline": {"name": "an empty sink", "value": round(base, 6)},
        "ratio": round(ms / base, 1), "target": f"< {SINK_TARGET_MS:g} ms",
    }


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true", help="print one JSON object with the figures")
    args = p.parse_args()
    with tempfile.TemporaryDirectory(prefix="genios-bench-report-") as tmp:
        tmp = Path(tmp)
        figures = [report_time(tmp), *flying_cost(tmp), sink_cost(tmp)]
    if args.json:
        print(json.dumps({"figures": figures}))
    else:
        for f in figures:
            print(f"{f['name']}: {f['value']} {f['unit']} (baseline {f['baseline']['name']}: "
                  f"{f['baseline']['value']}; ratio {f['ratio']}; target {f['target']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
