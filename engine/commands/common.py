"""What every engine-side command shares: --config, --state-dir, --glider, logging."""
from __future__ import annotations

import argparse
import logging
import math
import sys

from engine.config import GeniosConfig, load_config


def add_command(sub, name: str, func, help: str, description: str, *,
                config: str | None = None) -> argparse.ArgumentParser:
    """A pilot's tool without actions, `genios NAME ...`, run by `func(args)` (`config` as in add_action)."""
    return add_action(sub, name, func, help, description, config=config)


def add_tool(sub, name: str, help: str, description: str, *, dest: str | None = None, aliases=()):
    """A pilot's tool with actions, `genios NAME ACTION ...`: returns the actions' subparsers."""
    p = sub.add_parser(name, help=help, description=description, aliases=list(aliases))
    return p.add_subparsers(dest=dest or f"{name}_action", metavar="ACTION", required=True)


def add_action(actions, name: str, func, help: str, description: str | None = None, *,
               config: str | None = None) -> argparse.ArgumentParser:
    """One action of a tool, run by `func(args)`; `config`: "glider" adds --config, --state-dir and --glider,
    "all" the first two (every glider)."""
    a = actions.add_parser(name, help=help, description=description)
    if config is not None:
        add_config_args(a, glider=config == "glider")
    a.set_defaults(func=func)
    return a


def add_config_args(p: argparse.ArgumentParser, *, glider: bool = True) -> None:
    p.add_argument("--config", required=True, metavar="F", help="the GENIoS configuration file (YAML)")
    p.add_argument("--state-dir", metavar="DIR", help="overrides state_dir: where the journal and locks live")
    if glider:
        p.add_argument("--glider", metavar="NAME", help="which glider (needed when the config has several)")


def number(low: float | None = None, high: float | None = None, *, integer: bool = False,
           above: float | None = None):
    """An argparse type: a finite number within [low, high] (or > above), checked where it is parsed.

    `float()` reads 'inf' and 'nan'; a simulation of inf hours runs for ever and nan
    slips past every comparison, so both are refused here with the bound that applies.
    """
    def show(bound: float) -> str:
        return str(int(bound)) if integer else f"{bound:g}"

    def parse(text: str):
        try:
            value = int(text) if integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a {'whole ' if integer else ''}number") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
        if above is not None and not value > above:
            raise argparse.ArgumentTypeError(f"{text} must be more than {show(above)}")
        if low is not None and value < low:
            raise argparse.ArgumentTypeError(f"{text} must be at least {show(low)}")
        if high is not None and value > high:
            raise argparse.ArgumentTypeError(f"{text} must be at most {show(high)}")
        return value
    return parse


# SQLite's largest row id: a bigger plan number cannot exist (and would overflow the query).
plan_id = number(1, 2 ** 63 - 1, integer=True)


def load(args) -> GeniosConfig:
    return read_config(args.config, state_dir=args.state_dir)


def read_config(path, *, state_dir=None) -> GeniosConfig:
    """load_config, and a line on stderr for each old spelling the file still uses (it keeps working)."""
    config = load_config(path, state_dir=state_dir)
    for note in config.notes:
        print(note, file=sys.stderr)
    return config


def planner_args(p: argparse.ArgumentParser, help: str, *, old: str, old_choices: tuple[str, ...]) -> None:
    """`--planner naive|track|astar`, and the command's old spelling of it (still read, not in --help)."""
    from engine.settings.planner import PLANNERS

    p.add_argument("--planner", choices=PLANNERS, help=help)
    p.add_argument(old, dest="old_planner", choices=old_choices, help=argparse.SUPPRESS)


def planner_asked(args, command: str, old: str, meaning) -> str | None:
    """The planner --planner (or the old option, read by `meaning(old value, --planner)`) asks for; None: as configured.

    Given both, they must agree. A note says the new spelling, after the command (engine.cli prints
    a refusal as its one line): `args.planner_note`.
    """
    from engine.errors import UsageError

    if args.old_planner is None:
        return args.planner
    planner = meaning(args.old_planner, args.planner)
    if args.planner is not None and planner != args.planner:
        raise UsageError(f"{old} {args.old_planner} disagrees with --planner {args.planner} ({old} is its old "
                         "spelling): give --planner only")
    now = f"--planner {planner}" if planner else "the configured planner (track where it says naive): leave it out"
    args.planner_note = f"genios {command} {old} {args.old_planner} is now {now} (the old option still works)"
    return planner


def say_planner_note(args) -> None:
    if getattr(args, "planner_note", None):
        print(args.planner_note, file=sys.stderr)


def pilot_name() -> str:
    import getpass

    return f"pilot {getpass.getuser()}"


def through_the_engine(config: GeniosConfig, glider: str, command: str, ask):
    """A pilot's request goes through the running engine when one flies `glider` (it answers at once):
    `ask(client)`'s result, the client closed after. None when no engine runs: the caller writes the journal."""
    from engine.control.client import engine_flying

    client = engine_flying(config.state_dir, glider, client=f"{command} ({pilot_name()})")
    if client is None:
        return None
    try:
        return ask(client)
    finally:
        client.close()


class _UtcFormatter(logging.Formatter):
    converter = __import__("time").gmtime

    def formatTime(self, record, datefmt=None):  # noqa: N802 (logging's name)
        return super().formatTime(record, "%Y-%m-%dT%H:%M:%SZ")


class _Stderr(logging.StreamHandler):
    """Writes to whatever sys.stderr is now (a test's capture, a redirect), never to a closed one;
    a line that cannot be written (stderr on a full disk or a closed pipe) is dropped, not a traceback."""

    def __init__(self):
        super().__init__(sys.stderr)

    @property
    def stream(self):
        return sys.stderr

    @stream.setter
    def stream(self, value):
        pass

    def handleError(self, record):  # noqa: N802 (logging's name)
        pass


def setup_logging(verbose: bool = False, *, quiet: bool = False) -> None:
    """Readable lines on stderr: `2026-12-13T06:50:00Z INFO usf-sam: surfacing at ...`.

    quiet: warnings and errors only (a simulation's hundreds of cycles).
    """
    handler = _Stderr()
    handler.setFormatter(_UtcFormatter("%(asctime)s %(levelname)s %(message)s"))
    root = logging.getLogger("genios")
    root.handlers[:] = [handler]
    root.setLevel(logging.DEBUG if verbose else logging.WARNING if quiet else logging.INFO)
    root.propagate = False
