"""`genios mode set MODE` and `genios mode show`: the per-glider mode, kept in the journal."""
from __future__ import annotations

import getpass
from datetime import datetime, timezone

from engine.commands.common import add_config_args, load
from engine.errors import UsageError
from engine.run import pilot
from engine.journal.store import MODES, Journal


def register(sub) -> None:
    p = sub.add_parser("mode", help="show or set a glider's mode (manual, autonomous, dry_run)",
                       description="The mode is per glider and persisted; a running engine follows it "
                                   "from its next cycle.")
    actions = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    s = actions.add_parser("set", help="set the mode", description="manual: the pilot approves every upload; "
                           "autonomous: uploads within the safety rules; dry_run: never writes.")
    s.add_argument("mode", choices=MODES)
    add_config_args(s)
    s.add_argument("--reason", default="", help="why (goes into the journal)")
    s.set_defaults(func=set_mode)
    show = actions.add_parser("show", help="show every glider's mode")
    add_config_args(show, glider=False)
    show.set_defaults(func=show_mode)


def set_mode(args) -> int:
    """Through the running engine when there is one (it answers at once), else straight into the journal."""
    from engine.control.client import ConnectionLost, engine_flying

    config = load(args)
    g = config.glider(args.glider)
    by = f"pilot {getpass.getuser()}"
    client = engine_flying(config.state_dir, g.name, client=f"genios mode set ({by})")
    if client is not None:
        try:
            # No `by`: the engine knows who asks from the socket itself (engine.control.peer).
            answer = client.command("mode", g.name, mode=args.mode, reason=args.reason)
        except ConnectionLost as exc:
            raise UsageError(f"the engine went away before answering ({exc}): see genios mode show") from None
        finally:
            client.close()
        if not answer.ok:
            raise UsageError(answer.text)
        print(answer.text)
        return 0
    journal = Journal(config.journal_path)
    try:
        print(pilot.set_mode(journal, g.name, args.mode, default=g.mode, by=by,
                             reason=args.reason, now=datetime.now(timezone.utc)))
    finally:
        journal.close()
    return 0


def show_mode(args) -> int:
    config = load(args)
    journal = Journal(config.journal_path, readonly=True) if config.journal_path.exists() else None
    try:
        for g in config.gliders:
            mode = journal.mode(g.name) if journal else None
            print(f"{g.name}: {mode or g.mode}" + ("" if mode else " (from the configuration)"))
    finally:
        if journal:
            journal.close()
    return 0
