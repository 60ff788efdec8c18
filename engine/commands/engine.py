"""`genios engine run` (the headless engine), `genios engine stop` and `genios engine status`."""
from __future__ import annotations

import json
import os
import signal
import threading
import time

import logging

from engine.commands.common import add_config_args, load, setup_logging
from engine.errors import UsageError

log = logging.getLogger("genios.engine")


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

    stop = actions.add_parser("stop", help="stop the running engine (it finishes the cycles in progress)",
                              description="Asks the engine running for this state folder to stop, through its "
                                          "control socket (or with SIGTERM to the process holding the gliders' "
                                          "locks), and waits until it has.")
    add_config_args(stop, glider=False)
    stop.set_defaults(func=stop_engine)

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
    from engine.run.loop import Engine

    setup_logging(args.verbose)
    config = load(args)
    stop = threading.Event()
    if args.once:
        engine = Engine(config, gliders=args.glider).open()
        try:
            reports = engine.run_once()
            return 1 if any(r.error for r in reports) else 0
        finally:
            engine.close()
    return _run_served(config, args.glider, stop)


def _run_served(config, gliders, stop: threading.Event) -> int:
    """The engine with its control socket, and (a `simulation:` section) its simulated gliders live."""
    from engine.control.server import ControlServer, SocketInUse
    from engine.run.loop import Engine, utc_now
    from engine.simulate.live import LiveSimulation

    live = LiveSimulation(config) if config.simulation is not None else None
    if live is not None:
        config = live.config    # the simulated gliders' dockserver is the simulation's tree
    engine = Engine(config, gliders=gliders, clock=live.now if live else utc_now).open()
    server = None
    try:
        try:
            server = ControlServer(engine, clock_rate=live.speedup if live else 1.0).start()
            engine.add_sink(server.on_event)
        except SocketInUse as exc:
            log.warning("%s", exc)
        for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
            signal.signal(sig, lambda *_: stop.set())
        if live is not None:
            live.start(engine, stop)
        engine.run(stop)
        return 0
    finally:
        stop.set()
        if live is not None:
            live.join()
        if server is not None:
            server.close()
        engine.close()


STOP_WAIT_S = 120.0      # a cycle stuck on a dead dockserver link can take a while to give up


def stop_engine(args) -> int:
    from engine.control.client import ConnectionLost, ControlClient, EngineNotRunning
    from engine.run.lock import GliderLock

    config = load(args)
    locks = [GliderLock(config.state_dir, g.name) for g in config.gliders]
    try:
        client = ControlClient.connect(config.state_dir, client="genios engine stop")
    except EngineNotRunning:
        client = None
    if client is not None:
        try:
            pid = client.hello.get("engine_pid")
            answer = client.command("stop")
        except ConnectionLost:      # it went while we asked: what we wanted
            answer = None
        finally:
            client.close()
        if answer is not None and not answer.ok:
            raise UsageError(f"the engine refused to stop: {answer.text}")
        pids = {pid} if pid else set()
    else:
        pids = {lock.holder_pid() for lock in locks if lock.is_held_elsewhere()} - {None}
        if not pids:
            print(f"no engine is running for {config.state_dir}")
            return 0
        for pid in pids:
            try:
                os.kill(pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
            except PermissionError:
                raise UsageError(f"the engine (pid {pid}) belongs to another user: ask them, or its service "
                                 "manager, to stop it") from None
    deadline = time.monotonic() + STOP_WAIT_S
    while any(lock.is_held_elsewhere() for lock in locks):
        if time.monotonic() > deadline:
            raise UsageError(f"the engine (pid {', '.join(map(str, sorted(pids)))}) was asked to stop but still "
                             f"holds its gliders after {STOP_WAIT_S:g} s")
        time.sleep(0.1)     # waiting on another process's lock: nothing to wait on but the file
    print(f"engine stopped (pid {', '.join(map(str, sorted(pids)))})" if pids else "engine stopped")
    return 0


def show_status(args) -> int:
    from engine.run.status import engine_status, format_status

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
