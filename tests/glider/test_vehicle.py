"""The vehicle learned from its fixes: a glider of known speed is learned, the prior stands until enough dives,
and every dive that cannot tell the truth is skipped with its reason."""
from __future__ import annotations

import math
from dataclasses import dataclass

import pytest
from hypothesis import assume, given, strategies as st

from engine.geo import destination
from engine.glider import vehicle as v

T0 = 1_700_000_000.0
PRIOR = dict(prior_speed_mps=0.3, prior_interval_s=4 * 3600 + 720, prior_surface_s=720.0)


def track(speed: float, n: int, *, interval_s: float = 10 * 3600, surface_s: float = 300.0, bearing: float = 20.0,
          current=(0.05, -0.02), bias_deg: float = 0.0, intervals: list[float] | None = None, **edits) -> list[v.Fix]:
    """A glider running straight at `speed` through `current`, its fixes as it reports them
    (`intervals`: each dive's fix-to-fix time, else `interval_s` every dive)."""
    fixes, lat, lon, t = [], 52.0, -48.0, T0
    for k in range(n):
        interval_s = intervals[k] if intervals is not None and k < len(intervals) else interval_s
        # the engine's prediction of the dive knew the flow that carried it at the surface before it
        drift = (current[0] * surface_s, current[1] * surface_s) if k else None
        fixes.append(v.Fix(t, lat, lon, current=current if k else None, current_age_s=100.0,
                           last_dialog_s=t + surface_s - v.DIVE_DELAY_S, run_fraction=1.0 if k else None,
                           heading_miss_deg=bias_deg if k else None, surface_drift_m=drift, **edits.get(k, {})))
        under = interval_s - surface_s      # the current carries it all the time, at the surface too
        east = speed * under * math.sin(math.radians(bearing)) + current[0] * interval_s
        north = speed * under * math.cos(math.radians(bearing)) + current[1] * interval_s
        lat, lon = destination(lat, lon, math.degrees(math.atan2(east, north)), math.hypot(east, north))
        lat, lon, t = float(lat), float(lon), t + interval_s
    return fixes


def test_a_glider_of_known_speed_interval_and_surface_time_is_learned():
    got = v.learn(track(0.243, v.SPEED_WINDOW + 2, bias_deg=4.0), **PRIOR)
    assert got.learned and got.dives == v.SPEED_WINDOW
    assert got.speed_mps == pytest.approx(0.243, rel=0.01)
    assert got.interval_s == pytest.approx(10 * 3600)
    assert got.surface_s == pytest.approx(300.0)
    assert got.heading_bias_deg == pytest.approx(4.0)
    assert got.line().startswith("speed 0.24 m/s from the last 20 dives")


def test_until_enough_dives_the_configured_vehicle_stands():
    got = v.learn(track(0.2, v.MIN_DIVES), **PRIOR)      # MIN_DIVES fixes: one dive short
    assert not got.learned and got.speed_mps == 0.3
    assert "as configured" in got.line() and f"{v.MIN_DIVES} needed" in got.line()


@pytest.mark.parametrize("edit, why", [
    ({"current": (0.0, 0.0)}, "0, 0"),
    ({"current": None}, "no current estimate"),
    ({"current_age_s": 50 * 3600.0}, "older than the dive"),
    ({"current": (0.5, 0.3)}, "faster than the glider"),
    ({"run_fraction": 0.4}, "run 40% of a straight dive"),
    ({"abort_s": T0 + 3.5 * 10 * 3600}, "aborted between these fixes"),
])
def test_a_dive_that_cannot_tell_the_truth_is_skipped_and_says_why(edit, why):
    fixes = track(0.243, 8)
    fixes[4] = v.Fix(**{**fixes[4].__dict__, **edit})
    got = v.learn(fixes, **PRIOR)
    [(when, said)] = got.skipped
    assert when == fixes[4].time_s and why in said
    assert got.speed_mps == pytest.approx(0.243, rel=0.01)      # the others still tell it


def test_a_missed_surfacing_is_not_a_dive():
    fixes = track(0.243, 8)
    late = fixes[5:]
    fixes = fixes[:5] + [v.Fix(**{**f.__dict__, "time_s": f.time_s + 10 * 3600}) for f in late]
    got = v.learn(fixes, **PRIOR)
    assert any("a missed surfacing" in why for _, why in got.skipped)
    assert got.interval_s == pytest.approx(10 * 3600)


@given(speed=st.floats(0.12, 0.6), bias=st.floats(-20, 20), interval_h=st.floats(3, 12), n=st.integers(4, 20),
       surface_min=st.floats(1, 30), current=st.tuples(st.floats(-0.25, 0.25), st.floats(-0.25, 0.25)))
def test_whatever_the_vehicle_the_learner_finds_it(speed, bias, interval_h, n, surface_min, current):
    """Whatever its speed, schedule and the current that carries it (at the surface as underwater)."""
    assume(current != (0.0, 0.0) and math.hypot(*current) < speed)   # a real estimate, slower than the glider
    got = v.learn(track(speed, n, interval_s=interval_h * 3600, bias_deg=bias, surface_s=surface_min * 60,
                        current=current), prior_speed_mps=speed, prior_interval_s=4 * 3600, prior_surface_s=600)
    assert got.learned
    assert got.speed_mps == pytest.approx(speed, rel=1e-3)
    assert got.surface_s == pytest.approx(surface_min * 60)
    assert got.heading_bias_deg == pytest.approx(bias)


@pytest.mark.parametrize("short", range(1, 2 * v.WINDOW))
def test_the_times_follow_the_glider_whatever_the_speed_can_be_told_from(short):
    """`short` 5 h dives that tell the speed, then 10.5 h dives none of which was measured against a
    prediction (so none tells the speed): the interval is the 10.5 h all the same, never frozen at 5 h
    (when it was, no 10.5 h dive counted as one and none was ever measured again)."""
    long = v.WINDOW
    fixes = track(0.243, short + long + 1, intervals=[5 * 3600.0] * short + [10.5 * 3600.0] * long)
    for k in range(short + 1, len(fixes)):
        fixes[k] = v.Fix(**{**fixes[k].__dict__, "run_fraction": None})
    got = v.learn(fixes, **PRIOR)
    assert got.timed and got.interval_s == pytest.approx(10.5 * 3600)
    assert got.model(_Prior()).surfacing_interval_s == pytest.approx(10.5 * 3600 - 300.0)
    assert got.learned == (short >= v.MIN_DIVES)
    if got.learned:
        assert got.speed_mps == pytest.approx(0.243, rel=0.01)
    else:
        assert got.speed_mps == PRIOR["prior_speed_mps"] and "speed 0.30 m/s as configured, a fix every 10.5 h" \
            in got.line()


@dataclass(frozen=True)
class _Prior:
    """The configured glider model's fields the learner replaces."""

    speed_mps: float = 0.3
    surface_time_s: float = 720.0
    surfacing_interval_s: float = 4 * 3600.0
    heading_bias_deg: float = 0.0
    track_uncertainty_m: float = 0.0
    overrun_speed_fraction: float = 1.0
