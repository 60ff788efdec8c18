"""What a pilot may ask of the engine, checked in one place: change the mode, approve a plan.

The command line (no engine running), the engine's command queue (an engine running,
asked through its socket by the CLI or the TUI) call these same functions, so a
request is accepted or refused for the same reasons whoever asks. Each either
returns the one-line answer or raises `Refused` with the one-line reason.
"""
from __future__ import annotations

from datetime import datetime

from engine.journal.store import MODES, Journal


class Refused(Exception):
    """The request is not done: str() is the reason, one line."""


def set_mode(journal: Journal, glider: str, mode: str, *, default: str, by: str, reason: str, now: datetime) -> str:
    if mode not in MODES:
        raise Refused(f"unknown mode {mode!r}: one of {', '.join(MODES)}")
    before = journal.mode(glider) or default
    changed = journal.set_mode(glider, mode, now, by=by, reason=reason or f"mode {before} -> {mode} by {by}")
    return f"{glider}: mode {before} -> {mode}" if changed else f"{glider}: already {mode}"


def approve(journal: Journal, glider: str, plan_id: int | None, *, by: str, now: datetime):
    """Approve the newest proposed plan (or `plan_id`, which must be it). Returns the approved PlanRow."""
    newest = journal.last_plan(glider)
    if plan_id is not None:
        try:
            plan = journal.plan(plan_id)
        except (KeyError, OverflowError):
            raise Refused(f"{glider}: there is no plan #{plan_id} (see genios plan list)") from None
        if plan.glider != glider:
            raise Refused(f"plan #{plan.id} is for {plan.glider}, not {glider}")
    else:
        plan = newest
    if plan is None:
        raise Refused(f"{glider}: no plan to approve")
    if plan.state != "proposed":
        raise Refused(f"plan #{plan.id} is {plan.state} ({plan.reason}): only a proposed plan can be approved")
    if newest is not None and newest.id != plan.id:
        raise Refused(f"plan #{plan.id} is outdated: plan #{newest.id} is newer")
    latest = journal.last_surfacing(glider)
    if latest is not None and latest.id != plan.surfacing_id:
        raise Refused(f"plan #{plan.id} is outdated: the glider has surfaced since it was made")
    try:
        return journal.set_plan_state(plan.id, "approved", f"approved by {by}", now)
    except ValueError as exc:   # the engine moved it in the meantime (superseded by a new surfacing)
        raise Refused(f"plan #{plan.id} can no longer be approved: {exc}") from None
