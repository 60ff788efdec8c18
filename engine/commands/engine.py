"""`genios engine run` (the headless engine) and `genios engine status`."""
from __future__ import annotations

import json
import signal
import threading

from engine.commands.common import add_config_args, load, setup_logging


def register(sub) -> None:
    p = sub.add_parser("engine", help="run the headless engine, or show its status",
                       description="The GENIoS engine: polls the dockserver, plans, checks and uploads.")
    actions = p.add_subparsers(dest="action", metavar="ACTION", required=True)

    run = actions.add_parser("run", help="run the engine loop (or one cycle with --once)",
                             description="Run the engine for every configured glider until SIGTERM/SIGINT.")
    add_config_args(run, glider=False)
    run.add_argument("--glider", action="append", metavar="NAME", help="only this glider (repeatable)")
    run.add_argument("--once", action="store_true", help="run one cycle and exit")
    run.add_argument("-v", "--verbose", action="store_true", help="debug logging")
    run.set_defaults(func=run_engine)

    status = actions.add_parser("status", help="mode, last surfacing, last plan, health (from the journal)",
                                description="Status from the journal, whether or not an engine is running.")
    add_config_args(status, glider=False)
    status.add_argument("--json", action="store_true", help="one JSON object")
    status.set_defaults(func=show_status)

    watchdog = actions.add_parser("watchdog", help="call a pilot when no engine is flying a glider (run by a timer)",
                                  description="Checks that an engine holds every glider and finishes cycles; "
                                              "raises (and later clears) an engine alert through the alert channels. "
                                              "config/genios-watchdog.timer runs it; exit 1 while one is missing.")
    add_config_args(watchdog, glider=False)
    watchdog.set_defaults(func=run_watchdog)


def run_engine(args) -> int:
    from engine.loop import Engine

    setup_logging(args.verbose)
    config = load(args)
    stop = threading.Event()
    engine = Engine(config, gliders=args.glider).open()
    try:
        if args.once:
            reports = engine.run_once()
            return 1 if any(r.error for r in reports) else 0
        for sig in (signal.SIGTERM, signal.SIGINT):
            signal.signal(sig, lambda *_: stop.set())
        engine.run(stop)
        return 0
    finally:
        engine.close()


def show_status(args) -> int:
    from engine.status import engine_status, format_status

    config = load(args)
    status = engine_status(config)
    if args.json:
        print(json.dumps(status, indent=2))
    else:
        print(format_status(status))
    return 1 if status["journal_error"] else 0


def run_watchdog(args) -> int:
    from engine.alerts.watchdog import watch_engines

    setup_logging(quiet=True)
    config = load(args)
    problems = 0
    for w in watch_engines(config):
        if w.running and not w.open:
            print(f"{w.glider}: engine running (pid {w.pid}), last cycle {w.last_cycle or 'not yet'}")
            continue
        problems += 1
        print(f"{w.glider}: {w.open[0] if w.open else 'no engine running'}")
        for alert, attempts in w.sent:
            for a in attempts:
                print(f"    alert {alert.state} through {a.channel}: {'delivered' if a.ok else 'FAILED: ' + a.said}")
    return 1 if problems else 0
