"""What the engine tells its clients: typed events, read from the journal's decisions.

Every surfacing, plan, gate decision, upload, delivery, mode change and outage is a
row of the journal's append-only `decisions` table, written in the same transaction
as the change itself. The event stream is that table, tailed: so an event is never
sent for something that did not happen, a client that reconnects asks for the events
after the last id it saw and misses nothing, and what the CLI did (`genios mode set`)
shows up exactly like what the engine did.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field

SURFACING, PLAN, DECISION, UPLOAD, DELIVERY, MODE, HEALTH, GLIDER = (
    "surfacing", "plan", "decision", "upload", "delivery", "mode", "health", "glider")
KINDS = (SURFACING, PLAN, DECISION, UPLOAD, DELIVERY, MODE, HEALTH, GLIDER)


@dataclass(frozen=True)
class Event:
    id: int                 # the decision row's id: strictly increasing
    kind: str               # one of KINDS
    glider: str
    time: str               # UTC ISO 8601
    what: str               # the journal's kind of decision, e.g. "plan verified", "dockserver outage"
    text: str               # the one-line reason a pilot reads
    plan_id: int | None = None
    details: dict = field(default_factory=dict)

    def to_json(self) -> dict:
        return {"id": self.id, "kind": self.kind, "glider": self.glider, "time": self.time, "what": self.what,
                "text": self.text, "plan_id": self.plan_id, "details": self.details}


def kind_of(decision: str) -> str:
    """Which event a journal decision is."""
    if decision in ("surfacing", "fix rejected"):
        return SURFACING
    if decision in ("plan proposed", "plan refused"):
        return PLAN
    if decision == "plan verified":
        return UPLOAD
    if decision == "plan delivered":
        return DELIVERY
    if decision.startswith("plan "):
        return DECISION
    if decision == "mode":
        return MODE
    if decision.endswith((" outage", " recovered")):
        return HEALTH
    return GLIDER


def from_decision(row: dict) -> Event:
    try:
        details = json.loads(row.get("details") or "{}")
    except ValueError:
        details = {}
    return Event(id=int(row["id"]), kind=kind_of(row["kind"]), glider=row["glider"], time=row["time"],
                 what=row["kind"], text=row["reason"], plan_id=row.get("plan_id"),
                 details=details if isinstance(details, dict) else {})
