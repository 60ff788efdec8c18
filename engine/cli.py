"""The `genios` command: one entry point, one subcommand per pilot's tool.

Each tool lives in its own module under `engine.commands` and exposes
`register(subparsers)`, which adds its parser and sets `func` to the function
that runs it. `func(args)` returns the process exit status.
"""
from __future__ import annotations

import argparse
import importlib
import os
import sys

from engine.errors import ConfigError, StartupError, UsageError
from engine.lock import LockHeld
from engine.journal import JournalError

# Order is the order `genios --help` lists them in.
COMMAND_MODULES = (
    "engine.commands.log",
    "engine.commands.goto",
    "engine.commands.sim",
    "engine.commands.simulate",
    "engine.commands.engine",
    "engine.commands.plan",
    "engine.commands.mode",
    "engine.commands.config",
    "engine.commands.alerts",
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
        return int(args.func(args) or 0)
    except (UsageError, ConfigError, StartupError, LockHeld, JournalError) as exc:
        for line in str(exc).splitlines() or [""]:  # a ConfigError carries every problem, one per line
            _say(f"genios {args.command}: {line}")
        return 2
    except BrokenPipeError:  # `genios ... | head`
        return 0
    except KeyboardInterrupt:
        _say(f"genios {args.command}: interrupted")
        return 130
    except Exception as exc:  # noqa: BLE001 - a traceback in front of a pilot is a bug: one line instead
        if os.environ.get("GENIOS_DEBUG"):
            raise
        _say(f"genios {args.command}: internal error: {type(exc).__name__}: {exc} "
             "(a bug; GENIOS_DEBUG=1 shows where)")
        return 2


def _say(text: str) -> None:
    try:
        print(text, file=sys.stderr)
    except OSError:
        pass


if __name__ == "__main__":
    sys.exit(main())
