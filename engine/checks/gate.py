"""The gate: the one place that decides what happens to a plan, and why.

Every upload, withdrawal and refusal the engine makes is a `Decision` returned
here. `decide` is a pure function of what the engine knows at that moment: the
mode, the plan and the safety verdict on its parsed-back text, what `to-glider`
holds now, the newest surfacing and the time. The cycle acts on the answer and
journals it; nothing else moves a plan toward the glider.

The rules, in the order they are applied:

- A plan is valid only for the surfacing it was made from. Once a newer surfacing
  is known, an older plan is never uploaded: not yet sent, it is superseded; sitting
  in `to-glider`, it is withdrawn (in autonomous mode the newer plan normally
  replaces it first, by being uploaded over it).
- A plan made from a fix older than `max_fix_age_s` is never uploaded (withheld),
  and one already in `to-glider` is withdrawn: the glider must not dive on
  directions made for where it was hours ago.
- A plan the safety check refuses is refused, whatever the mode; so is one whose text
  no longer has the SHA-256 recorded when it was made and checked (edited in the journal).
- Then the mode: autonomous uploads; manual holds a proposed plan for the pilot
  and uploads an approved one; dry run uploads through the dry-run recorder
  (`engine.dockserver.dryrun`), which writes nothing to the dockserver, so dry run
  takes the same path as autonomous right up to the last write.
- A plan whose exact file is already in `to-glider` (an upload cut short by a
  crash after the rename) is confirmed, not sent again.
- A goto file in `to-glider` that GENIoS did not write (a pilot's, another engine's)
  is never overwritten: uploads wait until it is gone, and a plan of ours it
  replaced is superseded, never reported verified.

Which fixes may be planned from at all is `fix_problem`'s answer: a fix in the
future (a glider clock hours off, a garbled date) or older than the age limit is
recorded but never becomes "the latest surfacing". Which forecasts may be planned
on is `forecast_problem`'s: none older than `max_forecast_age_h`, none whose span
has ended.
"""
from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime

from engine.settings.modes import MODES

# What the cycle does with a plan.
UPLOAD = "upload"        # write it into to-glider (through the dry-run recorder in dry run)
HOLD = "hold"            # keep it proposed: the pilot decides (manual mode)
WITHDRAW = "withdraw"    # remove it from to-glider before the glider takes it
WITHHOLD = "withhold"    # never upload it (too old)
REFUSE = "refuse"        # it failed the safety check
SUPERSEDE = "supersede"  # a newer surfacing made it outdated before it left
CONFIRM = "confirm"      # its file is already in to-glider: record it verified
KEEP = "keep"            # nothing to do now (e.g. in to-glider, waiting for the glider)

ACTIONS = (UPLOAD, HOLD, WITHDRAW, WITHHOLD, REFUSE, SUPERSEDE, CONFIRM, KEEP)

# The plan state each action leaves behind (None: unchanged, or set by the upload itself).
STATE_AFTER = {UPLOAD: None, HOLD: None, WITHDRAW: "withdrawn", WITHHOLD: "withheld", REFUSE: "refused",
               SUPERSEDE: "superseded", CONFIRM: "verified", KEEP: None}

OPEN_STATES = ("proposed", "approved", "uploading", "verified")   # states the gate still rules on

# How far ahead of the engine's clock a fix may be: the glider's clock is GPS-set, the
# shore computer's NTP-set; more than this is a clock error or a garbled date.
CLOCK_AHEAD_TOLERANCE_S = 600.0


def fix_problem(fix_time: datetime, now: datetime, max_fix_age_s: float) -> str | None:
    """Why a fix must never be planned from (one sentence), or None when it may be."""
    ahead_s = (fix_time - now).total_seconds()
    if ahead_s > CLOCK_AHEAD_TOLERANCE_S:
        return (f"fix time {fix_time:%Y-%m-%d %H:%M:%SZ} is {_span(ahead_s)} in the future (a glider clock error "
                "or a garbled date?): recorded, never planned from")
    age_s = -ahead_s
    if age_s > max_fix_age_s:
        return (f"fix time {fix_time:%Y-%m-%d %H:%M:%SZ} is {_span(age_s)} old, more than max_fix_age_h "
                f"{max_fix_age_s / 3600:g}: recorded, never planned from")
    return None


def forecast_problem(*, source: str, issued: datetime | None, valid_until: datetime | None, now: datetime,
                     max_forecast_age_s: float) -> str | None:
    """Why the engine must not plan on this forecast now (one sentence), or None when it may.

    `issued` None: there is no forecast to plan on at all (`source` says why). A
    forecast issued longer ago than the limit is stale even where it still has
    values; one whose span ended before now has nothing left to say.
    """
    if issued is None:
        return f"no forecast to plan on ({source}): not planning until one can be read"
    age_s = (now - issued).total_seconds()
    if age_s > max_forecast_age_s:
        return (f"forecast {source} was issued {issued:%Y-%m-%d %H:%M:%SZ}, {_span(age_s)} ago, more than "
                f"max_forecast_age_h {max_forecast_age_s / 3600:g}: not planning on it")
    if valid_until is not None and valid_until < now:
        return (f"forecast {source} ends at {valid_until:%Y-%m-%d %H:%M:%SZ}, before now: not planning on it")
    return None


def _span(seconds: float) -> str:
    if seconds < 2 * 3600:
        return f"{seconds / 60:.0f} min"
    if seconds < 3 * 86400:
        return f"{seconds / 3600:.1f} h"
    if seconds < 2 * 365 * 86400:
        return f"{seconds / 86400:.0f} days"
    return f"{seconds / (365.25 * 86400):.0f} years"


@dataclass(frozen=True)
class PlanFacts:
    """What the gate needs to know of one plan."""

    id: int
    state: str
    surfacing_id: int          # the surfacing it was made from
    fix_time: datetime         # that surfacing's GPS fix
    sha256: str                # of its goto file text, recorded when the plan was made
    text_sha256: str           # of the text the journal holds now (differs: edited after it was checked)
    steering: str = ""         # how it steers when not on the forecast (forecast_trust.STEERING_AS_NAIVE), else ""


@dataclass(frozen=True)
class Latest:
    """The newest surfacing the journal holds for the glider."""

    surfacing_id: int
    fix_time: datetime


@dataclass(frozen=True)
class Decision:
    action: str
    reason: str                # one sentence for the journal, the log and the pilot

    @property
    def new_state(self) -> str | None:
        return STATE_AFTER[self.action]


def _age_h(now: datetime, then: datetime) -> float:
    return (now - then).total_seconds() / 3600.0


def decide(*, mode: str, plan: PlanFacts, verdict_problems: tuple[str, ...] | None,
           to_glider_sha: str | None, latest: Latest, now: datetime, max_fix_age_s: float,
           foreign: bool = False) -> Decision:
    """What to do with `plan` now, and why.

    `verdict_problems` is the safety check of the plan's parsed-back text (empty: it
    passes; None: not judged, which only a plan that can no longer be uploaded may be).
    `to_glider_sha` is the SHA-256 of the goto file `to-glider` holds now (None: none);
    `foreign` says GENIoS did not write that file (it matches none of its plans).
    """
    if mode not in MODES:
        raise ValueError(f"unknown mode {mode!r}")
    if plan.state not in OPEN_STATES:
        return Decision(KEEP, f"plan {plan.id} is {plan.state}: nothing more to decide")
    in_to_glider = to_glider_sha is not None and to_glider_sha == plan.sha256
    stale = plan.surfacing_id != latest.surfacing_id and latest.fix_time >= plan.fix_time
    age_h = _age_h(now, plan.fix_time)
    too_old = age_h * 3600.0 > max_fix_age_s
    limit_h = max_fix_age_s / 3600.0

    if plan.state == "verified":
        if foreign:
            return Decision(SUPERSEDE, f"plan {plan.id} was replaced in to-glider by a goto file GENIoS did not "
                                       f"write (SHA-256 {to_glider_sha[:12]})")
        if not in_to_glider:
            if stale:
                return Decision(SUPERSEDE, f"plan {plan.id} left to-glider without a delivery record, and a newer "
                                           f"surfacing ({latest.fix_time:%Y-%m-%d %H:%M:%SZ}) has come since")
            return Decision(KEEP, f"plan {plan.id} is no longer in to-glider; waiting for archive/ to confirm delivery")
        if stale:
            return Decision(WITHDRAW, f"plan {plan.id} was made from the fix at {plan.fix_time:%Y-%m-%d %H:%M:%SZ}; "
                                      f"the glider surfaced again at {latest.fix_time:%Y-%m-%d %H:%M:%SZ}, so it is "
                                      "outdated: withdrawn from to-glider before the glider takes it")
        if too_old:
            return Decision(WITHDRAW, f"plan {plan.id} was made from a fix {age_h:.1f} h old, more than "
                                      f"max_fix_age_h {limit_h:g}: withdrawn from to-glider")
        return Decision(KEEP, f"plan {plan.id} is in to-glider, waiting for the glider")

    # proposed, approved, uploading: not (known to be) in to-glider yet
    if stale:
        return Decision(SUPERSEDE, f"plan {plan.id} was made from the fix at {plan.fix_time:%Y-%m-%d %H:%M:%SZ}; a "
                                   f"newer surfacing ({latest.fix_time:%Y-%m-%d %H:%M:%SZ}) came before it was sent")
    if in_to_glider:
        return Decision(CONFIRM, f"plan {plan.id} is already in to-glider (same SHA-256): recorded, not sent again")
    if plan.text_sha256 != plan.sha256:
        return Decision(REFUSE, f"plan {plan.id}'s goto text was changed after it was made and checked (SHA-256 "
                                f"{plan.text_sha256[:12]} now, {plan.sha256[:12]} when made): never uploaded")
    if verdict_problems is None:
        raise ValueError(f"plan {plan.id} can still be uploaded: the gate needs its safety verdict")
    if verdict_problems:
        return Decision(REFUSE, "refused by the safety check: " + "; ".join(verdict_problems))
    if too_old:
        return Decision(WITHHOLD, f"made from a fix {age_h:.1f} h old, more than max_fix_age_h {limit_h:g}: "
                                  "never uploaded")
    if foreign:
        return Decision(HOLD, f"to-glider holds a goto file GENIoS did not write (SHA-256 {to_glider_sha[:12]}: a "
                              "pilot's or another engine's): not replacing it; remove it to let GENIoS upload")
    how = f"; {plan.steering}" if plan.steering else ""
    if mode == "autonomous":
        return Decision(UPLOAD, f"autonomous mode: passed the safety check{how}")
    if mode == "dry_run":
        return Decision(UPLOAD, f"dry run: passed the safety check{how}; recorded, never written to the dockserver")
    if plan.state == "proposed":
        return Decision(HOLD, "manual mode: waiting for the pilot's approval (genios plan approve)")
    return Decision(UPLOAD, "manual mode: approved by the pilot")
