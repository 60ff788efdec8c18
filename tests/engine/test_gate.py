"""The gate, mode by mode and state by state: every decision the engine can make about a plan."""
from __future__ import annotations

from datetime import datetime, timedelta, timezone

import pytest

from engine.checks import gate
from engine.checks.gate import CONFIRM, HOLD, KEEP, REFUSE, SUPERSEDE, UPLOAD, WITHDRAW, WITHHOLD, Latest, PlanFacts
from engine.journal.store import PLAN_STATES, PLAN_TRANSITIONS

NOW = datetime(2023, 3, 10, 12, 0, tzinfo=timezone.utc)
SHA = "a" * 64
MAX_AGE_S = 6 * 3600.0
MODES = ("autonomous", "manual", "dry_run")
OPEN = ("proposed", "approved", "uploading", "verified")
CLOSED = tuple(s for s in PLAN_STATES if s not in OPEN)

# Situations: (plan made from surfacing 1 at fix time, latest surfacing, what to-glider holds, safety problems)
FRESH = dict(fix=NOW - timedelta(minutes=5), latest=1, to_glider=None, problems=())
IN_TO_GLIDER = dict(FRESH, to_glider=SHA)
OTHER_FILE = dict(FRESH, to_glider="b" * 64)
NEWER_IN = dict(FRESH, latest=2, to_glider=SHA)
NEWER_OUT = dict(FRESH, latest=2)
TOO_OLD = dict(FRESH, fix=NOW - timedelta(hours=7))
TOO_OLD_IN = dict(TOO_OLD, to_glider=SHA)
REFUSED = dict(FRESH, problems=("waypoint 1 is outside the operating area (operating_area)",))
EDITED = dict(FRESH, text="c" * 64)     # the journal's text no longer has the hash recorded when it was checked
EDITED_IN = dict(EDITED, to_glider=SHA)

SITUATIONS = {"fresh": FRESH, "in to-glider": IN_TO_GLIDER, "another file queued": OTHER_FILE,
              "newer surfacing, file queued": NEWER_IN, "newer surfacing, file gone": NEWER_OUT,
              "too old": TOO_OLD, "too old, file queued": TOO_OLD_IN, "fails the safety check": REFUSED,
              "text edited after the check": EDITED, "text edited, the checked file queued": EDITED_IN}

# What a careful pilot expects, written out: situation -> state -> (autonomous, manual, dry_run).
EXPECTED = {
    "fresh": {"proposed": (UPLOAD, HOLD, UPLOAD), "approved": (UPLOAD,) * 3, "uploading": (UPLOAD,) * 3,
              "verified": (KEEP,) * 3},
    "in to-glider": {"proposed": (CONFIRM,) * 3, "approved": (CONFIRM,) * 3, "uploading": (CONFIRM,) * 3,
                     "verified": (KEEP,) * 3},
    "another file queued": {"proposed": (UPLOAD, HOLD, UPLOAD), "approved": (UPLOAD,) * 3,
                            "uploading": (UPLOAD,) * 3, "verified": (KEEP,) * 3},
    "newer surfacing, file queued": {"proposed": (SUPERSEDE,) * 3, "approved": (SUPERSEDE,) * 3,
                                     "uploading": (SUPERSEDE,) * 3, "verified": (WITHDRAW,) * 3},
    "newer surfacing, file gone": {"proposed": (SUPERSEDE,) * 3, "approved": (SUPERSEDE,) * 3,
                                   "uploading": (SUPERSEDE,) * 3, "verified": (SUPERSEDE,) * 3},
    "too old": {"proposed": (WITHHOLD,) * 3, "approved": (WITHHOLD,) * 3, "uploading": (WITHHOLD,) * 3,
                "verified": (KEEP,) * 3},
    "too old, file queued": {"proposed": (CONFIRM,) * 3, "approved": (CONFIRM,) * 3, "uploading": (CONFIRM,) * 3,
                             "verified": (WITHDRAW,) * 3},
    "fails the safety check": {"proposed": (REFUSE,) * 3, "approved": (REFUSE,) * 3, "uploading": (REFUSE,) * 3,
                               "verified": (KEEP,) * 3},
    "text edited after the check": {"proposed": (REFUSE,) * 3, "approved": (REFUSE,) * 3,
                                    "uploading": (REFUSE,) * 3, "verified": (KEEP,) * 3},
    # what to-glider holds is the file that was checked: recorded as it is, the edit never sent
    "text edited, the checked file queued": {"proposed": (CONFIRM,) * 3, "approved": (CONFIRM,) * 3,
                                             "uploading": (CONFIRM,) * 3, "verified": (KEEP,) * 3},
}


def decide(state: str, mode: str, situation: dict) -> gate.Decision:
    plan = PlanFacts(id=7, state=state, surfacing_id=1, fix_time=situation["fix"], sha256=SHA,
                     text_sha256=situation.get("text", SHA))
    latest_time = situation["fix"] if situation["latest"] == 1 else situation["fix"] + timedelta(hours=4)
    return gate.decide(mode=mode, plan=plan, verdict_problems=situation["problems"],
                       to_glider_sha=situation["to_glider"], latest=Latest(situation["latest"], latest_time),
                       now=NOW, max_fix_age_s=MAX_AGE_S)


CASES = [(name, state, mode) for name in SITUATIONS for state in PLAN_STATES for mode in MODES]


@pytest.mark.parametrize("situation, state, mode", CASES)
def test_every_mode_and_state(situation, state, mode):
    d = decide(state, mode, SITUATIONS[situation])
    if state in CLOSED:
        assert d.action == KEEP            # a closed plan is history: nothing ever sends it
    else:
        assert d.action == EXPECTED[situation][state][MODES.index(mode)], d.reason
    assert d.reason and "\n" not in d.reason
    if d.new_state is not None:            # the gate never asks the journal for a move it refuses
        assert d.new_state in PLAN_TRANSITIONS[state]


def test_reasons_say_why_in_the_pilots_words():
    assert "waiting for the pilot's approval" in decide("proposed", "manual", FRESH).reason
    assert "dry run" in decide("proposed", "dry_run", FRESH).reason
    withdrawn = decide("verified", "manual", NEWER_IN).reason
    assert "surfaced again" in withdrawn and "withdrawn" in withdrawn
    assert "7.0 h old, more than max_fix_age_h 6" in decide("approved", "manual", TOO_OLD).reason
    assert "outside the operating area" in decide("proposed", "autonomous", REFUSED).reason


def test_a_plan_that_could_still_go_must_be_judged():
    with pytest.raises(ValueError, match="safety verdict"):
        decide("proposed", "autonomous", dict(FRESH, problems=None))
    assert decide("verified", "autonomous", dict(FRESH, problems=None)).action == KEEP


def test_an_unknown_mode_is_a_bug_not_a_default():
    with pytest.raises(ValueError, match="unknown mode"):
        decide("proposed", "yolo", FRESH)
