"""The alert rules and the pager are pure, like the gate: they decide from their arguments alone.

Read from the source (tests/test_layers.py's walk): no journal, health file, dockserver,
clock, network or process of their own; the facts are read for them (engine.alerts.facts)
and what they decide is sent by others (engine.alerts.delivery).
"""
from __future__ import annotations

from tests.test_layers import engine_modules, imports, within

PURE = ("engine.alerts.conditions", "engine.alerts.pager", "engine.alerts.alert")
ALLOWED = ("engine.alerts.conditions", "engine.alerts.pager", "engine.alerts.alert", "engine.alerts.settings",
           "engine.geo", "engine.checks.safety", "engine.utc", "engine.schema", "engine.errors")
IMPURE_STDLIB = {"sqlite3", "smtplib", "socket", "ssl", "subprocess", "threading", "urllib", "http", "os", "time",
                 "email", "json"}


def test_the_alert_rules_and_the_pager_are_pure():
    found = []
    for name, path in engine_modules().items():
        if name not in PURE:
            continue
        for imported in imports(path):
            top = imported.partition(".")[0]
            if top == "engine" and not within(imported, *ALLOWED):
                found.append(f"{name} imports {imported}")
            if top in IMPURE_STDLIB:
                found.append(f"{name} imports {imported}")
    assert found == []


def test_the_engine_reaches_the_channels_only_through_the_watch():
    users = sorted(name for name, path in engine_modules().items()
                   if any(within(i, "engine.alerts.channels", "engine.alerts.delivery") for i in imports(path))
                   and not within(name, "engine.alerts", "engine.commands"))
    assert users == []
