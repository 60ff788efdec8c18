"""`genios plan list|show|approve`: the pilot's view of plans and the manual-mode gate."""
from __future__ import annotations

import getpass
import json

from engine.commands.common import add_config_args, load, setup_logging
from engine.errors import UsageError


def register(sub) -> None:
    p = sub.add_parser("plan", help="list, show or approve plans",
                       description="Plans are proposed by the engine; in manual mode nothing is uploaded "
                                   "until the pilot approves.")
    actions = p.add_subparsers(dest="action", metavar="ACTION", required=True)

    ls = actions.add_parser("list", help="the glider's plans, newest last")
    add_config_args(ls)
    ls.add_argument("--json", action="store_true")
    ls.set_defaults(func=list_plans)

    show = actions.add_parser("show", help="one plan with its goto file")
    add_config_args(show)
    show.add_argument("plan_id", type=int, nargs="?", help="default: the newest plan")
    show.set_defaults(func=show_plan)

    ap = actions.add_parser("approve", help="approve the newest proposed plan for upload",
                            description="Approves the newest proposed plan. If no engine is running for "
                                        "the glider, uploads it now; otherwise the engine uploads it within "
                                        "one poll.")
    add_config_args(ap)
    ap.add_argument("--plan", type=int, metavar="ID", help="the plan to approve (must be the newest)")
    ap.set_defaults(func=approve_plan)


def _journal_and_glider(args):
    from engine.store import Journal

    config = load(args)
    g = config.glider(args.glider)
    if not config.journal_path.exists():
        raise UsageError(f"no journal at {config.journal_path}: the engine has not run yet")
    return config, g, Journal(config.journal_path)


def list_plans(args) -> int:
    from engine.utc import utc_iso

    config, g, journal = _journal_and_glider(args)
    try:
        plans = journal.plans(g.name)
    finally:
        journal.close()
    if args.json:
        print(json.dumps([{"id": p.id, "state": p.state, "reason": p.reason, "created_at": utc_iso(p.created_at),
                           "controller": p.controller, "sha256": p.sha256,
                           "waypoints": p.details.get("waypoints", [])} for p in plans], indent=2))
        return 0
    if not plans:
        print(f"{g.name}: no plans yet")
    for p in plans:
        print(f"#{p.id:<4} {p.created_at:%Y-%m-%d %H:%M:%SZ} {p.controller:<6} {p.state:<10} {p.reason}")
    return 0


def show_plan(args) -> int:
    config, g, journal = _journal_and_glider(args)
    try:
        plan = journal.plan(args.plan_id) if args.plan_id else journal.last_plan(g.name)
    except KeyError as exc:
        raise UsageError(str(exc).strip("'\"")) from None
    finally:
        journal.close()
    if plan is None:
        raise UsageError(f"{g.name}: no plans yet")
    print(f"plan #{plan.id} for {plan.glider}: {plan.state} ({plan.reason})")
    for w in plan.details.get("warnings", []):
        print(f"  warning: {w}")
    print(plan.goto_text, end="")
    return 0


def approve_plan(args) -> int:
    from datetime import datetime, timezone

    from engine.lock import GliderLock, LockHeld
    from engine.runner import local_dockserver
    from engine.service import GliderEngine

    setup_logging()
    config, g, journal = _journal_and_glider(args)
    now = datetime.now(timezone.utc)
    try:
        newest = journal.last_plan(g.name)
        plan = journal.plan(args.plan) if args.plan else newest
        if plan is None:
            raise UsageError(f"{g.name}: no plan to approve")
        if plan.state != "proposed":
            raise UsageError(f"plan #{plan.id} is {plan.state} ({plan.reason}): only a proposed plan can be approved")
        if newest is not None and newest.id != plan.id:
            raise UsageError(f"plan #{plan.id} is outdated: plan #{newest.id} is newer")
        journal.set_plan_state(plan.id, "approved", f"approved by pilot {getpass.getuser()}", now)
        lock = GliderLock(config.state_dir, g.name)
        try:
            lock.acquire()
        except LockHeld:
            print(f"plan #{plan.id} approved; the running engine uploads it at its next poll")
            return 0
        try:
            engine = GliderEngine(g, journal, local_dockserver(g), clock=lambda: datetime.now(timezone.utc),
                                  horizon_h=config.horizon_h)
            row = engine.upload(journal.plan(plan.id))
        finally:
            lock.release()
        if row is None:
            print(f"plan #{plan.id} was refused at upload: {journal.plan(plan.id).reason}")
            return 1
        print(f"plan #{plan.id} approved, uploaded and verified ({row.reason})")
        return 0
    finally:
        journal.close()
