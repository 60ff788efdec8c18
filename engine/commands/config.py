"""`genios config check --config F` and `genios config keys`: is this file usable, and what may it say."""
from __future__ import annotations

from engine.commands.common import add_action, add_tool

NAME = "config"


def register(sub) -> None:
    actions = add_tool(sub, NAME, "check a configuration file, list every key",
                       "Check a GENIoS configuration file, or print the table of every key it may hold.")
    check = add_action(actions, "check", run_check, "load a configuration as the engine would and report every problem",
               "Load the file exactly as the engine and the simulator do. Prints 'F: ok (N gliders: "
               "names)' (exit status 0) or every problem, one line each naming the file, the line and the "
               "setting (exit status 2).")
    check.add_argument("--config", required=True, metavar="F", help="the GENIoS configuration file (YAML)")
    add_action(actions, "keys", run_keys, "print every configuration key as a Markdown table",
               "Print the key tables of config/README.md (path, type, default, bounds, description), "
               "generated from the schema.")


def run_check(args) -> int:
    from engine.commands.common import read_config

    config = read_config(args.config)  # ConfigError: the CLI prints every line and exits 2
    names = ", ".join(g.name for g in config.gliders)
    count = len(config.gliders)
    print(f"{args.config}: ok ({count} glider{'s' if count != 1 else ''}: {names})")
    return 0


def run_keys(args) -> int:
    from engine.config_docs import key_table

    print(key_table())
    return 0
