"""Predicted vs actual, used: when the surfacings keep missing their predictions, stop trusting the forecast.

Every plan predicts where the glider will surface; every fix says where it did. The
miss (predicted position to the fix, metres) is journaled with the surfacing
(`Journal.set_surfacing_prediction`: the predicted position, from which the miss is
the distance). `judge` reads the last `misses` of them:

- their mean above `distrust_above_m`: the engine says so in one line ("the last 3
  surfacings missed their predictions by 1.4 km on average"), and in autonomous mode
  it stops trusting the forecast;
- distrusted, their mean below `trust_below_m`: it trusts the forecast again.
Both switches are journal decisions ("forecast distrusted", "forecast trusted"), and
the state is the glider's journal state `forecast_trust`, which the cycle consults
before each plan and `genios engine status` / the TUI snapshot show.

What "not trusting" means: the plan is the naive one (aim at the target itself; the
glider's own current correction, m_water_vx/vy, still aims it off the measured flow),
predicted on the forecast. Why naive and not, say, the forecast replaced by the
glider's recent mean current: naive is the baseline every figure is measured
against, it uses nothing of the forecast, and it is never far off (README: it reached
the mooring in 72.5 h where GENIoS on a forecast missing its residual took 179 h);
the glider's recent mean is itself a forecast (persistence), and a wrong one on a
tidal shelf, where a 4 h dive's mean says little about the next dive's tide. The
prediction still uses the forecast, so the misses keep measuring the forecast: when
it recovers (GliADCIRC has learned the residual, a new forecast cycle arrived) the
misses come down and GENIoS steers on it again. A gap between the two thresholds
keeps a forecast near the limit from flipping every surfacing.
"""
from __future__ import annotations

from dataclasses import dataclass

from engine.geo import distance_m

TRUSTED, DISTRUSTED = "trusted", "distrusted"


@dataclass(frozen=True)
class TrustRules:
    misses: int = 3                 # how many of the latest surfacings are averaged
    distrust_above_m: float = 1400.0
    trust_below_m: float = 1000.0
    enabled: bool = True            # off: the engine still says when misses are large, never switches


@dataclass(frozen=True)
class Verdict:
    state: str                      # TRUSTED | DISTRUSTED: what the engine does from now on
    mean_m: float | None            # the mean of the last `misses` misses (None: not that many yet)
    line: str | None                # one line for the pilot when the misses are large, else None
    changed: bool                   # the state switched on this surfacing


def miss_line(misses: list[float]) -> str:
    mean = sum(misses) / len(misses)
    size = f"{mean / 1000:.1f} km" if mean >= 1000 else f"{mean:.0f} m"
    return f"the last {len(misses)} surfacings missed their predictions by {size} on average"


def judge(misses: list[float], state: str, rules: TrustRules, *, autonomous: bool) -> Verdict:
    """The forecast's trust after a surfacing: `misses` oldest first (metres), `state` the trust before it."""
    recent = misses[-rules.misses:] if rules.misses > 0 else []
    if len(recent) < rules.misses or not recent:
        return Verdict(state, None, None, False)
    mean = sum(recent) / len(recent)
    large = mean > rules.distrust_above_m
    line = miss_line(recent) if large else None
    new = state
    if state == DISTRUSTED and (mean < rules.trust_below_m or not autonomous or not rules.enabled):
        new = TRUSTED
    elif state != DISTRUSTED and large and autonomous and rules.enabled:
        new = DISTRUSTED
    return Verdict(new, mean, line, new != state)


def recent_misses(journal, glider: str, count: int) -> list[float]:
    """The prediction misses (m) of the glider's latest `count` fixes that had a prediction, oldest first."""
    rows = [s for s in journal.surfacings(glider, limit=4 * count + 4, rejected=False) if s.predicted_lat is not None]
    return [float(distance_m(s.lat, s.lon, s.predicted_lat, s.predicted_lon)) for s in rows[-count:]]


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
