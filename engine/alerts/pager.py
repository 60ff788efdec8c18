"""What to send, like a good pilot's pager: one alert per event, reminders while it lasts, cleared when it ends.

`page(...)` is pure: from the conditions that hold now (engine.alerts.conditions) and the
alerts still open in the journal (the newest message of each key not yet cleared), it
says which messages to send:

- a condition with no open alert: **raised**;
- an open alert whose condition now has another event (a second abort, a new outage): a
  new **raised** (the pilot must hear of it), not a reminder;
- an open alert whose condition still holds, `reminder_s` after its last message: a
  **reminder**;
- an open alert whose condition no longer holds: **cleared**, with how it ended.

`scope` limits which open alerts this evaluation may clear: the watchdog, which sees only
whether an engine runs, must not clear the engine's alerts about the glider.
"""
from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime
from typing import Callable, Iterable, Mapping

from engine.alerts.alert import CLEARED, RAISED, REMINDER
from engine.alerts.conditions import Condition
from engine.utc import parse_utc, utc_iso


@dataclass(frozen=True)
class Page:
    """One message to journal and send."""

    kind: str
    key: str
    event: str
    state: str                 # raised | reminder | cleared
    text: str
    details: Mapping


def page(*, conditions: Iterable[Condition], open_alerts: Iterable[Mapping], now: datetime, reminder_s: float,
         ended: Callable[[Mapping], str], scope: Callable[[str], bool] | None = None) -> list[Page]:
    """The messages due now for one glider. `open_alerts` are journal rows (key, event, state, time, details)."""
    open_by_key = {a["key"]: a for a in open_alerts}
    out: list[Page] = []
    holding = set()
    for c in conditions:
        holding.add(c.key)
        o = open_by_key.get(c.key)
        if o is None or o["event"] != c.event:
            out.append(Page(c.kind, c.key, c.event, RAISED, c.text, {**c.details, "raised_at": utc_iso(now)}))
            continue
        since_last = (now - parse_utc(o["time"])).total_seconds()
        if reminder_s > 0 and since_last >= reminder_s:
            raised_at = (o.get("details") or {}).get("raised_at", o["time"])
            out.append(Page(c.kind, c.key, c.event, REMINDER,
                            f"reminder, still so since {parse_utc(raised_at):%Y-%m-%d %H:%M}Z: {c.text}",
                            {**c.details, "raised_at": raised_at}))
    for key, o in open_by_key.items():
        if key in holding or (scope is not None and not scope(key)):
            continue
        out.append(Page(o["kind"], key, o["event"], CLEARED, ended(o),
                        {**(o.get("details") or {}), "cleared_at": utc_iso(now)}))
    return out

