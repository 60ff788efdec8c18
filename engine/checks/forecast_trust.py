"""Predicted vs actual, used: when the surfacings keep missing their predictions, stop trusting the forecast.

Every plan predicts where the glider will surface; every fix says where it did. The
miss (predicted position to the fix, metres) is journaled with the surfacing
(`Journal.set_surfacing_prediction`: the predicted position, from which the miss is
the distance). `judge` reads the last `misses` of them:

- their mean above `distrust_above_m`: the engine says so in one line ("the last 3
  surfacings missed their predictions by 1.4 km on average"), and in autonomous mode
  it stops trusting the forecast;
- their mean more than `worse_than_naive_m` above the misses of the same surfacings
  predicted on what naive steers by (the glider's own last current estimate carried
  through the dive: `naive_belief`; none before its first estimate), over the last
  `misses` or as many as there are: the forecast is worse than no forecast, and GENIoS
  would lose to naive by steering on it, so it stops (a forecast whose tide is four
  times the truth's is caught after its second dive, long before its misses average
  1.4 km) and says "forecast distrusted: steering as naive until the misses fall";
- distrusted, their mean below `trust_below_m` and no more than naive's: it trusts
  the forecast again (GliADCIRC has learned what it gets wrong, a new cycle came).
Both switches are journal decisions ("forecast distrusted", "forecast trusted"), and
the state is the glider's journal state `forecast_trust`, which the cycle consults
before each plan and `genios engine status` / the TUI snapshot show.

What "not trusting" means: the plan is the naive one (aim at the target itself; the
glider's own current correction, m_water_vx/vy, still aims it off the measured flow),
predicted on the forecast. Why naive and not, say, the forecast replaced by the
glider's recent mean current: naive is the baseline every figure is measured
against, it uses nothing of the forecast, and it is never far off (README: where GENIoS on
a forecast missing its residual took more than twice as long to the mooring);
the glider's recent mean is itself a forecast (persistence), and a wrong one on a
tidal shelf, where a 4 h dive's mean says little about the next dive's tide. The
prediction still uses the forecast, so the misses keep measuring the forecast: when
it recovers (GliADCIRC has learned the residual, a new forecast cycle arrived) the
misses come down and GENIoS steers on it again. A gap between the two thresholds
keeps a forecast near the limit from flipping every surfacing.
"""
from __future__ import annotations

import json
from dataclasses import dataclass

from engine.geo import distance_m
from engine.settings.trust import TrustRules  # noqa: F401 (the rules judge() reads)

TRUSTED, DISTRUSTED = "trusted", "distrusted"


@dataclass(frozen=True)
class Verdict:
    state: str                      # TRUSTED | DISTRUSTED: what the engine does from now on
    mean_m: float | None            # the mean of the last `misses` misses (None: not that many yet)
    line: str | None                # one line for the pilot when the misses are large, else None
    changed: bool                   # the state switched on this surfacing
    naive_mean_m: float | None = None   # the same surfacings' mean miss predicted on naive's belief


STEERING_AS_NAIVE = "forecast distrusted: steering as naive until the misses fall"
TRUSTED_AGAIN = "forecast trusted again: steering on it"


def naive_belief(estimate):
    """The flow naive steers by for the next dive: the glider's own current estimate, carried (None: still water).

    A naive glider aims off by its last m_water_vx/vy for the whole dive (its current
    correction); predicting the list it flies in that flow is what "no forecast" expects.
    None before the glider has an estimate (none, or the firmware's 0, 0): then naive knows
    nothing and the forecast nothing the glider has measured (GliADCIRC learns from that very
    dive), so that dive compares nothing: compared with still water, a forecast missing a steady
    residual was distrusted on its first miss, and the glider, sent at the target from off the
    line, stayed off it after GliADCIRC had learned the residual (README, "Never worse than naive?").
    """
    from engine.flow.analytic import Uniform

    if estimate is None or not all(isinstance(c, (int, float)) for c in estimate) or tuple(estimate) == (0.0, 0.0):
        return None
    return Uniform(float(estimate[0]), float(estimate[1]))


def miss_line(misses: list[float]) -> str:
    mean = sum(misses) / len(misses)
    size = f"{mean / 1000:.1f} km" if mean >= 1000 else f"{mean:.0f} m"
    if len(misses) == 1:
        return f"the last surfacing missed its prediction by {size}"
    return f"the last {len(misses)} surfacings missed their predictions by {size} on average"


def judge(misses: list[float], state: str, rules: TrustRules, *, autonomous: bool,
          naive_misses: list[float | None] | None = None) -> Verdict:
    """The forecast's trust after a surfacing: `misses` oldest first (metres), `state` the trust before it.

    `naive_misses`: the same surfacings' misses predicted on naive's belief (None where not made),
    aligned with `misses` at the newest end.
    """
    recent = misses[-rules.misses:] if rules.misses > 0 else []
    naive = _paired(recent, naive_misses)
    worse = naive is not None and naive[0] - naive[1] > rules.worse_than_naive_m
    if len(recent) < rules.misses or not recent:
        # too few for the mean's verdict, not for naive's: a forecast worse than none is not steered on
        if state != DISTRUSTED and worse and autonomous and rules.enabled:
            return Verdict(DISTRUSTED, naive[0], None, True, naive[1])
        return Verdict(state, None, None, False, None if naive is None else naive[1])
    mean = sum(recent) / len(recent)
    large = mean > rules.distrust_above_m
    line = miss_line(recent) if large else None
    new = state
    no_better = naive is not None and naive[0] > naive[1]
    if state == DISTRUSTED and (mean < rules.trust_below_m and not no_better or not autonomous or not rules.enabled):
        new = TRUSTED
    elif state != DISTRUSTED and (large or worse) and autonomous and rules.enabled:
        new = DISTRUSTED
    return Verdict(new, mean, line, new != state, None if naive is None else naive[1])


def _paired(recent: list[float], naive_misses) -> tuple[float, float] | None:
    """(forecast mean, naive mean) over the recent surfacings that have both, or None."""
    if not naive_misses:
        return None
    pairs = [(f, n) for f, n in zip(recent[::-1], list(naive_misses)[::-1]) if n is not None]
    if not pairs:
        return None
    return sum(f for f, _ in pairs) / len(pairs), sum(n for _, n in pairs) / len(pairs)


def measured(pairs: list[tuple[float, float | None]], rules: TrustRules) -> bool:
    """Has a surfacing measured the forecast against naive's belief and found it no worse (`pairs`: recent_pairs)?"""
    return any(n is not None and f - n <= rules.worse_than_naive_m for f, n in pairs)


def recent_misses(journal, glider: str, count: int) -> list[float]:
    """The prediction misses (m) of the glider's latest `count` fixes that had a prediction, oldest first."""
    return [f for f, _ in recent_pairs(journal, glider, count)]


def recent_pairs(journal, glider: str, count: int) -> list[tuple[float, float | None]]:
    """(the forecast's miss, naive's belief's miss or None) of the latest `count` fixes with a prediction, oldest first.

    Naive's miss is journaled with the surfacing's decision (`naive_miss_m`).
    """
    rows = [s for s in journal.surfacings(glider, limit=4 * count + 4, rejected=False) if s.predicted_lat is not None]
    rows = rows[-count:]
    naive = {}
    if rows:
        for d in journal.decisions(glider, "surfacing"):
            details = json.loads(d["details"] or "{}")
            if (details.get("surfacing_id") or 0) >= rows[0].id:
                naive[details["surfacing_id"]] = details.get("naive_miss_m")
    return [(float(distance_m(s.lat, s.lon, s.predicted_lat, s.predicted_lon)), naive.get(s.id)) for s in rows]


def trust_status(journal, glider: str, rules: TrustRules | None) -> dict:
    """For `genios engine status` and the TUI snapshot: the recent misses, their mean, the forecast's trust."""
    rules = rules or TrustRules()
    misses = recent_misses(journal, glider, max(rules.misses, 5))
    recent = misses[-rules.misses:]
    state = journal.get_state(glider, "forecast_trust", None) or {"state": TRUSTED}
    mean = sum(recent) / len(recent) if len(recent) == rules.misses else None
    return {"misses_m": [round(m, 1) for m in misses], "mean_m": None if mean is None else round(mean, 1),
            "averaged": rules.misses, "trust": state["state"], "since": state.get("since"),
            "reason": state.get("reason"),
            "message": miss_line(recent) if mean is not None and mean > rules.distrust_above_m else None}
