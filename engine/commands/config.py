"""`genios config check --config F` and `genios config keys`: is this file usable, and what may it say."""
from __future__ import annotations

NAME = "config"


def register(sub) -> None:
    p = sub.add_parser(
        NAME,
        help="check a configuration file, list every key",
        description="Check a GENIoS configuration file, or print the table of every key it may hold.",
    )
    actions = p.add_subparsers(dest="config_action", metavar="ACTION", required=True)
    check = actions.add_parser(
        "check",
        help="load a configuration as the engine would and report every problem",
        description="Load the file exactly as the engine and the simulator do. Prints 'F: ok (N gliders: "
        "names)' (exit status 0) or every problem, one line each naming the file, the line and the "
        "setting (exit status 2).",
    )
    check.add_argument("--config", required=True, metavar="F", help="the GENIoS configuration file (YAML)")
    check.set_defaults(func=run_check)
    keys = actions.add_parser(
        "keys",
        help="print every configuration key as a Markdown table",
        description="Print the key tables of config/README.md (path, type, default, bounds, description), "
        "generated from the schema.",
    )
    keys.set_defaults(func=run_keys)


def run_check(args) -> int:
    from engine.config import load_config

    config = load_config(args.config)  # ConfigError: the CLI prints every line and exits 2
    names = ", ".join(g.name for g in config.gliders)
    count = len(config.gliders)
    print(f"{args.config}: ok ({count} glider{'s' if count != 1 else ''}: {names})")
    return 0


def run_keys(args) -> int:
    from engine.config_docs import key_table

    print(key_table())
    return 0
