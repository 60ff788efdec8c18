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
