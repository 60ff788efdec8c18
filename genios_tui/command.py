"""`genios tui --config F [--state-dir D]`: the pilot's screen, attached to the engine for that state folder.

Registered in `engine.cli`'s command list by name, so `genios` has one entry point; this
module imports nothing of Textual until the command runs (`genios engine status` on a
headless host never loads it). If no engine answers on the state folder's socket one is
started in the background first (engine.control.launch): the screen is a client, and
quitting it (or losing the SSH session) leaves the engine flying.
"""
from __future__ import annotations

import sys

from engine.commands.common import add_command, load
from engine.errors import UsageError


def register(sub) -> None:
    add_command(sub, "tui", run_tui, "the pilot's terminal screen (starts the engine in the background if needed)",
                "Four panes (Glider status, Surfacing log, Track, Flow comparison) and the "
                                   "autonomy switch, attached to the engine running for the state folder; one is "
                                   "started in the background when none runs. Quitting leaves the engine running "
                                   "(stop it with genios engine stop).", config="glider")


def run_tui(args) -> int:
    if not (sys.stdin.isatty() and sys.stdout.isatty()):
        raise UsageError("needs a terminal (run it in one; over SSH use ssh -t); `genios engine status` prints "
                         "the same facts as text")
    config = load(args)
    if args.glider:
        config.glider(args.glider)      # a one-line error now, not an empty screen
    from engine.control.launch import start_engine
    from engine.control.server import socket_answers
    from engine.control.protocol import socket_path

    if not socket_answers(socket_path(config.state_dir)):
        pid = start_engine(config.path, config.state_dir)
        print(f"started the engine in the background (pid {pid}; log {config.state_dir / 'engine.log'})",
              file=sys.stderr)
    from genios_tui.app import GeniosApp

    GeniosApp(config.state_dir, glider=args.glider).run()
    return 0
