"""The `genios` command: one entry point, one subcommand per pilot's tool.

Each tool lives in its own module under `engine.commands` and exposes
`register(subparsers)`, which adds its parser and sets `func` to the function
that runs it. `func(args)` returns the process exit status.
"""
from __future__ import annotations

import argparse
import importlib
import sys

from engine.errors import ConfigError, UsageError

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
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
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


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (UsageError, ConfigError) as exc:
        for line in str(exc).splitlines() or [""]:  # a ConfigError carries every problem, one per line
            print(f"genios {args.command}: {line}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # `genios ... | head`
        return 0


if __name__ == "__main__":
    sys.exit(main())
