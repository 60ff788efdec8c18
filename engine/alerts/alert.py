"""One alert: what a pilot's pager, mailbox or chat receives.

Every alert is one JSON object, the same through every channel and in the journal:

    {"id": 17, "kind": "overdue", "glider": "usf-sam", "time": "2023-03-10T08:52:00Z",
     "state": "raised", "text": "usf-sam is overdue: ..."}

`id` is the journal's, so a receiver can tell a retried delivery from a new alert.
"""
from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime

from engine.utc import utc_iso

# What calls a pilot.
OVERDUE = "overdue"          # no surfacing by the expected time (and the notice when it finally calls in)
ABORT = "abort"              # an abort, a reset, or an unexpected reason for surfacing
HEALTH = "health"            # leak detect, vacuum, battery, charge past their limits; device errors rising
ENGINE = "engine"            # the engine cannot do its job: degraded, stalled, plans refused, process gone
OFF_MISSION = "off_mission"  # far from its target or line for too long, or outside its operating area
IMPLAUSIBLE = "implausible"  # input GENIoS will not plan from: another vehicle's dialog, an impossible fix, a forecast
                             # without a usable value at the glider (engine.checks.plausibility)
TEST = "test"                # `genios alerts test`: proves a channel works
KINDS = (OVERDUE, ABORT, HEALTH, ENGINE, OFF_MISSION, IMPLAUSIBLE)
ALL_KINDS = KINDS + (TEST,)

RAISED, REMINDER, CLEARED = "raised", "reminder", "cleared"
STATES = (RAISED, REMINDER, CLEARED)


@dataclass(frozen=True)
class Alert:
    id: int | None
    kind: str
    glider: str
    time: datetime
    state: str
    text: str

    def to_json(self) -> dict:
        return {"id": self.id, "kind": self.kind, "glider": self.glider, "time": utc_iso(self.time),
                "state": self.state, "text": self.text}

    @property
    def subject(self) -> str:
        """A short first line (e-mail subject, chat title)."""
        what = {RAISED: "", REMINDER: " (reminder)", CLEARED: " (cleared)"}.get(self.state, "")
        return f"GENIoS {self.glider}: {self.kind.replace('_', ' ')}{what}"
