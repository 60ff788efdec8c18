"""What calling a pilot costs the engine: nothing a surfacing would notice.

1. A cycle while a delivery hangs. The first real unit_1033 surfacing (its clock moved
   to now, as the engine tests do) raises a battery alert (a limit the log is below); its
   e-mail channel is a dead mail server (a TCP black hole on 127.0.0.1 that accepts and
   never answers), beside a working webhook. While the mail worker waits on it, the
   first dialog of the second real surfacing is appended: timed until the `run_once()`
   that has its goto file verified (bench_engine.py's warm trial). Baseline, same run,
   interleaved: the same with no alert channel. Target: within 10 % of the baseline
   (the sending is the channel workers', never the cycle's).

2. One alert check (facts from the journal and the health file, conditions, pager) of a
   glider with 90 days of 4-hourly surfacings in its journal. Baseline, same run: one
   idle engine cycle of that glider (nothing new in the logs). Target: less than that cycle
   (it runs once per loop, beside every glider's cycle; headless, every few seconds).

    python tests/benchmarks/bench_alerts.py [--json]
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from datetime import datetime, timedelta, timezone
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1]))
sys.path.insert(0, str(HERE))

import yaml  # noqa: E402

from bench_engine import GLIDER, REAL_LOG, dialog_source, first_dialog, logs_dir, make_site  # noqa: E402
from engine.config import load_config  # noqa: E402
from engine.run.loop import Engine  # noqa: E402
from tests.alerts.receivers import BlackHole, WebhookServer  # noqa: E402
from tests.relive import relive_bytes, relive_name, shift_to_now  # noqa: E402

TRIALS = 25
LATER_LOG = "unit_1033_20250126T115841_network_net_0.log"
CHECKS = 200
DAYS = 90
LOW_BATTERY = [{"sensor": "m_battery", "label": "battery", "min": 16.0}]   # unit_1033 reports about 15.05 V


def site_with_alerts(root: Path, channels: list) -> Path:
    config = make_site(root)
    data = yaml.safe_load(config.read_text())
    data["alerts"] = {"channels": channels, "health": {"limits": LOW_BATTERY}}
    config.write_text(yaml.safe_dump(data, sort_keys=False))
    return config


def upload_trial(root: Path, channels: list, first: tuple[str, bytes], second: tuple[str, bytes],
                 hole: BlackHole | None) -> float:
    """Seconds from the second surfacing's first dialog to its verified upload (the first one raised the alert)."""
    engine = Engine(load_config(site_with_alerts(root, channels))).open()
    try:
        engine.run_once()
        (logs_dir(root) / first[0]).write_bytes(first[1])
        held = len(hole.accepted) if hole is not None else 0
        engine.run_once()                      # uploads, and raises the battery alert: the mail worker hangs
        if not engine.journal.alerts(GLIDER):
            raise SystemExit("bench_alerts: the first surfacing raised no alert")
        while hole is not None and len(hole.accepted) == held:   # connected, waiting for a greeting
            time.sleep(0.001)
        # ... and the webhook's delivery journaled: only the hung mail delivery overlaps what is timed.
        while hole is not None and not any(d["state"] == "delivered" for a in engine.journal.alerts(GLIDER)
                                           for d in a["deliveries"]):
            time.sleep(0.001)
            engine.alerts.record_deliveries()
        t0 = time.perf_counter()
        (logs_dir(root) / second[0]).write_bytes(second[1])
        for _ in range(3):
            report = engine.run_once()[0]
            if report.uploads:
                break
        elapsed = time.perf_counter() - t0
        if not report.uploads:
            raise SystemExit(f"bench_alerts: no verified upload: {report}")
    finally:
        if hole is not None:
            for conn in hole.accepted:         # the dead server goes away: its worker gives up at once
                conn.close()
        engine.close()
    return elapsed


def measure_upload() -> tuple[dict, str]:
    name, chunk, source = dialog_source()
    later = Path(REAL_LOG).with_name(LATER_LOG)
    if not later.is_file():
        raise SystemExit(f"bench_alerts: {later} is absent; set GENIOS_SHARED_DATA to the shared data folder")
    # The engine never plans from a fix hours old: the logs' clock is moved to now (tests/relive.py).
    # dialog_source() has already moved the first log's; the second is moved by the same shift here.
    shift = shift_to_now()
    first = name, chunk
    second = relive_name(later.name, shift), relive_bytes(first_dialog(later.read_bytes()), shift)
    hole, hook = BlackHole(), WebhookServer()
    dead = [{"type": "email", "name": "dead mail", "host": "127.0.0.1", "port": hole.port, "security": "none",
             "to": ["p@example.org"], "from_address": "g@example.org", "timeout_s": 60},
            hook.channel(name="chat")]
    with tempfile.TemporaryDirectory(prefix="bench_alerts_") as tmp:
        tmp = Path(tmp)
        upload_trial(tmp / "warm", [], first, second, None)
        with_dead, without = [], []
        for i in range(TRIALS):     # interleaved, so machine noise falls on both alike
            with_dead.append(upload_trial(tmp / f"dead{i}", dead, first, second, hole))
            without.append(upload_trial(tmp / f"none{i}", [], first, second, None))
    hook.close()
    hole.close()
    value, base = statistics.median(with_dead), statistics.median(without)
    figure = {"name": "log byte to verified upload of the next surfacing while the alert of the last one hangs "
                      "on a dead mail server (beside a working webhook), real unit_1033 logs",
              "value": round(value, 4), "unit": "s",
              "baseline": {"name": "the same with no alert channel", "value": round(base, 4)},
              "ratio": round(value / base, 2), "target": "within 10 % of the baseline"}
    text = (f"log byte -> verified upload while a mail delivery hangs: median {value * 1000:.1f} ms over {TRIALS}; "
            f"without channels {base * 1000:.1f} ms -> ratio {value / base:.2f}; target within 10 %: "
            f"{'met' if value <= 1.1 * base else 'NOT met'}")
    return figure, text


def measure_check() -> tuple[dict, str]:
    from engine.slocum.dialog import parse_log_bytes, surfacing_to_json

    name, chunk, _ = dialog_source()
    [s] = parse_log_bytes(chunk, name).surfacings
    data = surfacing_to_json(s)
    with tempfile.TemporaryDirectory(prefix="bench_alerts_check_") as tmp:
        root = Path(tmp)
        start = datetime(2025, 1, 1, tzinfo=timezone.utc)
        now = start
        engine = Engine(load_config(site_with_alerts(root, [])), clock=lambda: now).open()
        try:
            with engine.journal.transaction():
                for i in range(DAYS * 6):
                    t = start + timedelta(hours=4 * i)
                    engine.journal.record_surfacing(GLIDER, t, s.lat + 0.001 * (i % 7), s.lon, name, data, t)
            now = start + timedelta(hours=4 * DAYS * 6)
            engine.run_once()
            checks, cycles = [], []
            for _ in range(CHECKS):
                t0 = time.perf_counter()
                engine.alerts.check()
                checks.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                engine.gliders[0].cycle()
                cycles.append(time.perf_counter() - t0)
        finally:
            engine.close()
    value, base = statistics.median(checks), statistics.median(cycles)
    figure = {"name": f"one alert check of a glider with {DAYS} days of 4-hourly surfacings",
              "value": round(value, 5), "unit": "s",
              "baseline": {"name": "one idle engine cycle of the same glider", "value": round(base, 5)},
              "ratio": round(value / base, 2), "target": "< 1 idle cycle"}
    text = (f"alert check, {DAYS * 6} surfacings: median {value * 1000:.2f} ms over {CHECKS}; idle cycle "
            f"{base * 1000:.2f} ms -> ratio {value / base:.2f}; target < 1 idle cycle: {'met' if value < base else 'NOT met'}")
    return figure, text


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true", help="print one JSON object with the figures")
    args = p.parse_args()
    upload, upload_text = measure_upload()
    check, check_text = measure_check()
    if args.json:
        print(json.dumps({"figures": [upload, check]}))
    else:
        print(upload_text)
        print(check_text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
