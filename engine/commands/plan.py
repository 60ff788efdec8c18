"""`genios plan list|show|approve`: the pilot's view of plans and the manual-mode gate."""
from __future__ import annotations

import json

from engine.commands.common import add_config_args, load, pilot_name, plan_id, setup_logging, through_the_engine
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
    show.add_argument("plan_id", type=plan_id, nargs="?", help="default: the newest plan")
    show.set_defaults(func=show_plan)

    ap = actions.add_parser("approve", help="approve the newest proposed plan for upload",
                            description="Approves the newest proposed plan. If an engine runs for the glider "
                                        "it uploads the plan at its next poll; otherwise this runs one engine "
                                        "cycle, which uploads it.")
    add_config_args(ap)
    ap.add_argument("--plan", type=plan_id, metavar="ID", help="the plan to approve (must be the newest)")
    ap.set_defaults(func=approve_plan)


def _journal_and_glider(args, *, readonly: bool = True):
    from engine.journal.store import Journal

    config = load(args)
    g = config.glider(args.glider)
    return config, g, Journal(config.journal_path, create=False, readonly=readonly)


def list_plans(args) -> int:
    """The plans, oldest first. A damaged row is left out with a line on stderr saying which (exit status 1):
    the pilot still sees every plan that can be read, and that the journal needs restoring."""
    import sys

    from engine.utc import utc_iso

    config, g, journal = _journal_and_glider(args)
    damaged = []
    try:
        plans = journal.plans(g.name, damaged=damaged)
    finally:
        journal.close()
    for exc in damaged:
        print(f"genios plan: {exc} (not listed)", file=sys.stderr)
    if args.json:
        print(json.dumps([{"id": p.id, "state": p.state, "reason": p.reason, "created_at": utc_iso(p.created_at),
                           "planner": p.planner, "sha256": p.sha256,
                           "waypoints": p.details.get("waypoints", [])} for p in plans], indent=2))
        return 1 if damaged else 0
    if not plans and not damaged:
        print(f"{g.name}: no plans yet")
    for p in plans:
        print(f"#{p.id:<4} {p.created_at:%Y-%m-%d %H:%M:%SZ} {p.planner:<6} {p.state:<10} {p.reason}")
    return 1 if damaged else 0


def show_plan(args) -> int:
    config, g, journal = _journal_and_glider(args)
    try:
        plan = journal.plan(args.plan_id) if args.plan_id else journal.last_plan(g.name)
    except KeyError:
        raise UsageError(f"{g.name}: there is no plan #{args.plan_id} (see genios plan list)") from None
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
    """Approve the newest proposed plan; the gate uploads it (the running engine, or one cycle run here).

    There is one write path: approval only records the pilot's decision. If an engine
    holds the glider it uploads the plan at its next poll; otherwise this command runs
    one engine cycle for the glider, the same cycle, gate and upload the engine runs.
    """
    from datetime import datetime, timezone

    from engine.run.lock import GliderLock
    from engine.run.pilot import Refused, approve

    setup_logging()
    config = load(args)
    g = config.glider(args.glider)
    by = pilot_name()
    done = through_the_engine(config, g.name, "genios plan approve",
                              lambda client: _approve_through(client, g.name, args.plan))
    if done is not None:
        return done
    config, g, journal = _journal_and_glider(args, readonly=False)
    try:
        plan = approve(journal, g.name, args.plan, by=by, now=datetime.now(timezone.utc))
    except Refused as exc:
        raise UsageError(str(exc)) from None
    finally:
        journal.close()
    if GliderLock(config.state_dir, g.name).is_held_elsewhere():
        print(f"plan #{plan.id} approved; the running engine uploads it at its next poll "
              f"(within {config.poll_interval_s:g} s)")
        return 0
    return _one_cycle(config, g.name, plan.id)


UPLOAD_WAIT_S = 60.0   # the engine uploads at once; a slow dockserver link may take a while
_OUTCOMES = ("plan verified", "plan refused", "plan withheld", "plan superseded")


def _approve_through(client, glider: str, plan_id: int | None) -> int:
    """Ask the engine, print its answer, then what became of the upload (its events say)."""
    import time

    from engine.control.client import ConnectionLost

    try:
        # No `by`: the engine knows who asks from the socket itself (engine.control.peer).
        answer = client.command("approve", glider, plan_id=plan_id)
        if not answer.ok:
            raise UsageError(answer.text)
        print(answer.text)
        approved = answer.details.get("plan_id", plan_id)
        deadline = time.monotonic() + UPLOAD_WAIT_S
        while time.monotonic() < deadline:
            message = client.read(deadline - time.monotonic())
            if message is None:
                break
            event = message.get("event") if message.get("type") == "event" else None
            if event and event.get("plan_id") == approved and event.get("what") in _OUTCOMES:
                print(f"plan #{approved} {event['what'].split(' ', 1)[1]}: {event['text']}")
                return 0 if event["what"] == "plan verified" else 1
    except ConnectionLost as exc:
        raise UsageError(f"the engine went away before answering ({exc}): see genios plan list") from None
    print(f"the engine has not confirmed the upload within {UPLOAD_WAIT_S:g} s: see genios plan list")
    return 1


def _one_cycle(config, glider: str, plan_id: int) -> int:
    from engine.run.lock import LockHeld
    from engine.run.loop import Engine

    try:
        engine = Engine(config, gliders=[glider]).open()
    except LockHeld:
        print(f"plan #{plan_id} approved; the engine that just started uploads it at its next poll")
        return 0
    try:
        [report] = engine.run_once()
        plan = engine.journal.plan(plan_id)
    finally:
        engine.close()
    if plan.state == "verified":
        print(f"plan #{plan_id} approved, uploaded and verified ({plan.reason})")
        return 0
    why = f": {report.error}" if report.error else ""
    print(f"plan #{plan_id} approved but not uploaded: it is {plan.state} ({plan.reason}){why}")
    return 1
