"""The `genios` command: one entry point, one subcommand per pilot's tool.

Each tool lives in its own module under `engine.commands` and exposes
`register(subparsers)`, which adds its parser and sets `func` to the function
that runs it. `func(args)` returns the process exit status.
"""
from __future__ import annotations

import argparse
import errno
import importlib
import os
import sys

from engine.errors import ConfigError, StartupError, UsageError
from engine.run.lock import LockHeld
from engine.journal.store import JournalError

# Order is the order `genios --help` lists them in.
COMMAND_MODULES = (
    "engine.commands.log",
    "engine.commands.goto",
    "engine.commands.sim",
    "engine.commands.simulate",
    "engine.commands.engine",
    "engine.commands.plan",
    "engine.commands.route",
    "engine.commands.mode",
    "engine.commands.config",
    "engine.commands.report",
    "engine.commands.flow",
    "engine.commands.dockserver",
    "engine.commands.alerts",
    "engine.commands.replay",
    "genios_tui.command",       # the TUI registers here by name; engine/ never imports it
)


class Parser(argparse.ArgumentParser):
    """argparse, but a bad argument is one line (no usage block), exit status 2."""

    def error(self, message: str):
        _say(f"{self.prog}: {message} (see {self.prog} --help)")
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="genios",
        description="GENIoS: autonomous navigation for Slocum gliders.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name == name:  # a tool not built yet
                continue
            raise
        module.register(sub)
    return parser


# Options whose value may start with a minus sign (a southern latitude, a western longitude):
# argparse takes `--waypoint -33.5,151.25` for two options, so such values are glued on
# with '=' before parsing.
SIGNED_VALUE_OPTIONS = ("--waypoint", "--at")


def _glue_signed_values(argv: list[str]) -> list[str]:
    out: list[str] = []
    args = iter(argv)
    for arg in args:
        if arg in SIGNED_VALUE_OPTIONS:
            value = next(args, None)
            if value is not None and value[:1] == "-" and (value[1:2].isdigit() or value[1:2] == "."):
                out.append(f"{arg}={value}")
            else:
                out += [arg] if value is None else [arg, value]
            continue
        out.append(arg)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(_glue_signed_values(sys.argv[1:] if argv is None else list(argv)))
    except SystemExit as exc:   # --help (0) or a bad argument (2, already said in one line)
        return exc.code if isinstance(exc.code, int) else 2
    try:
        code = int(args.func(args) or 0)
        sys.stdout.flush()
        return code
    except (UsageError, ConfigError, StartupError, LockHeld, JournalError) as exc:
        for line in str(exc).splitlines() or [""]:  # a ConfigError carries every problem, one per line
            _say(f"genios {args.command}: {line}")
        return 2
    except BrokenPipeError:  # `genios ... | head`
        _silence_stdout()
        return 0
    except OSError as exc:
        if not _stdout_works() or (exc.filename is None and exc.errno in (errno.ENOSPC, errno.EIO, errno.EBADF)):
            # standard output on a full disk, a dead terminal
            _silence_stdout()
            _say(f"genios {args.command}: cannot write the output: {exc.strerror or exc}")
        else:
            where = f"{exc.filename}: " if exc.filename else ""
            _say(f"genios {args.command}: {where}{exc.strerror or exc}")
        return 2
    except KeyboardInterrupt:
        _say(f"genios {args.command}: interrupted")
        return 130
    except Exception as exc:  # noqa: BLE001 - a traceback in front of a pilot is a bug: one line instead
        if os.environ.get("GENIOS_DEBUG"):
            raise
        _say(f"genios {args.command}: internal error: {type(exc).__name__}: {exc} "
             "(a bug; GENIOS_DEBUG=1 shows where)")
        return 2


def _stdout_works() -> bool:
    try:
        sys.stdout.flush()
        return True
    except OSError:
        return False


def _silence_stdout() -> None:
    """Point stdout at /dev/null, so the interpreter's last flush at exit does not print a traceback."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):
        pass


def _say(text: str) -> None:
    try:
        print(text, file=sys.stderr)
    except OSError:
        pass


if __name__ == "__main__":
    sys.exit(main())
