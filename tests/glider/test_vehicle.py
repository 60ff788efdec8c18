"""The vehicle learned from its fixes: a glider of known speed is learned, the prior stands until enough dives,
and every dive that cannot tell the truth is skipped with its reason."""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import pytest
from hypothesis import assume, given, strategies as st

from engine.geo import destination
from engine.glider import vehicle as v

T0 = 1_700_000_000.0
PRIOR = dict(prior_speed_mps=0.3, prior_interval_s=4 * 3600 + 720, prior_surface_s=720.0)


def track(speed: float, n: int, *, interval_s: float = 10 * 3600, surface_s: float = 300.0, bearing: float = 20.0,
          current=(0.05, -0.02), bias_deg: float = 0.0, intervals: list[float] | None = None,
          distance_m: float | None = None, biases: list[float] | None = None, **edits) -> list[v.Fix]:
    """A glider running straight at `speed` through `current`, its fixes as it reports them
    (`intervals`: each dive's fix-to-fix time, else `interval_s` every dive; `distance_m`: each dive runs
    that far through the water whatever its time, its speed whatever makes it so; `biases`: each dive's
    heading miss, else `bias_deg`)."""
    fixes, lat, lon, t = [], 52.0, -48.0, T0
    for k in range(n):
        interval_s = intervals[k] if intervals is not None and k < len(intervals) else interval_s
        if biases is not None and k:
            bias_deg = biases[k - 1]         # the heading miss the fix at the end of dive k - 1 reports
        if distance_m is not None:
            speed = distance_m / (interval_s - surface_s)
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


def test_a_glider_whose_heading_swings_over_each_dive_is_learned_at_its_speed_not_its_chords():
    # its current correction off, the glider steers for a far waypoint from its dead reckoning and its heading
    # swings: each dive's straight chord is 0.5 % shorter than its run at 0.30 m/s, as the model predicted
    # it (the eddy's last dives); the chord over the time learned 0.2985 m/s, a glider slower than it is
    fixes = [replace(f, run_fraction=0.995) if f.run_fraction is not None else f
             for f in track(0.3 * 0.995, v.SPEED_WINDOW + 2)]
    got = v.learn(fixes, **PRIOR)
    assert got.learned and got.speed_mps == pytest.approx(0.3, rel=1e-4)


def test_until_enough_dives_the_configured_vehicle_stands():
    got = v.learn(track(0.2, v.MIN_DIVES), **PRIOR)      # MIN_DIVES fixes: one dive short
    assert not got.learned and got.speed_mps == 0.3
    assert "as configured" in got.line() and f"{v.MIN_DIVES} needed" in got.line()


@pytest.mark.parametrize("edit, why", [
    ({"heading_miss_deg": -167.0}, "-167 deg off the model's course"),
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


# Sunfish's autoballast moves its pump from dive to dive: a dive sunk more slowly takes longer (9.6 to 12 h)
# and makes the same yos, so it runs about the same 9 km through the water. A glider whose longer dives are
# more yos runs further at its speed.
PUMPED = [10.3, 9.7, 11.6, 10.1, 12.0, 9.8, 10.9, 11.3, 10.0, 11.8, 10.5, 9.9, 11.1, 10.2, 11.5] * 2


def test_a_dive_sunk_more_slowly_goes_no_further_and_the_next_fix_is_predicted_so():
    """Every whole dive 9 km through the water whatever its time: learned as such (a dive that runs long
    flies on at 0 % of its speed), the speed is the one of the dive the model expects, and the prediction
    read when a long dive surfaces is 9 km out, not the 10 km+ a speed flown all the longer dive makes."""
    from engine.glider.goto_list import WaypointList
    from engine.gplan.model import GliderModel
    from engine.gplan.next_fix import predict_next_fix

    got = v.learn(track(0.0, len(PUMPED) + 1, intervals=[h * 3600 for h in PUMPED], distance_m=9000.0), **PRIOR)
    assert got.learned and got.overrun_speed_fraction == pytest.approx(0.0, abs=0.05)
    assert got.speed_mps * got.underwater_s == pytest.approx(9000.0, rel=0.05)
    assert "a dive running long flying on at 0% of it" in got.line()
    model = got.model(GliderModel(speed_mps=0.3, waypoint_radius_m=100.0))
    assert model.overrun_speed_fraction == got.overrun_speed_fraction
    far = WaypointList(((53.0, -48.0),), num_legs_to_run=1, list_when_wpt_dist_m=100.0)
    nxt = predict_next_fix((52.0, -48.0), T0, far, model, None, None)
    long_dive = T0 + model.surface_time_s + 12.0 * 3600
    assert math.hypot(*nxt.water_at(long_dive)) == pytest.approx(9000.0, rel=0.05)
    flown_on = replace(model, overrun_speed_fraction=1.0)      # the learner before: the speed all dive long
    overshoot = math.hypot(*predict_next_fix((52.0, -48.0), T0, far, flown_on, None, None).water_at(long_dive))
    assert overshoot > 10_000.0


def test_a_glider_whose_longer_dives_are_more_yos_flies_on_at_its_speed():
    got = v.learn(track(0.25, len(PUMPED) + 1, intervals=[h * 3600 for h in PUMPED]), **PRIOR)
    assert got.overrun_speed_fraction == pytest.approx(1.0)
    assert got.speed_mps == pytest.approx(0.25, rel=1e-3)
    assert "running long" not in got.line()


def test_until_the_dives_say_it_clearly_a_dive_that_runs_long_flies_on_at_its_speed():
    """Dives of about one length (the twin's) or too few: the prior, 1."""
    assert v.learn(track(0.25, 30), **PRIOR).overrun_speed_fraction == 1.0
    few = track(0.0, v.MIN_OVERRUN_DIVES, intervals=[h * 3600 for h in PUMPED], distance_m=9000.0)
    assert v.learn(few, **PRIOR).overrun_speed_fraction == 1.0


def test_the_heading_bias_follows_the_latest_dives():
    """Its compass was off +8 deg for seven dives, -4 deg for the last three: the bias flown next is -4 (the
    median of the ten, the learner's before, was still +8); a single odd dive moves it not."""
    got = v.learn(track(0.25, 11, biases=[8.0] * 7 + [-4.0] * 3), **PRIOR)
    assert got.heading_bias_deg == pytest.approx(-4.0)
    odd = v.learn(track(0.25, 11, biases=[8.0] * 9 + [-4.0]), **PRIOR)
    assert odd.heading_bias_deg == pytest.approx(8.0)


@given(st.lists(st.floats(-30, 30), min_size=1, max_size=12))
def test_the_recent_median_is_one_of_the_values_and_the_median_of_equal_ones(values):
    got = v.recent_median(values)
    assert got in values
    assert v.recent_median([values[0]] * len(values)) == values[0]


def test_speeds_that_spread_from_dive_to_dive_do_not_pass_for_a_pump():
    """gsim's imperfect glider: each dive's speed ±12 % and its time ±6.5 %, one independent of the other (a
    longer dive is more yos at its speed): the slope of distance on time is noisy, and the prior stands."""
    import random

    draw = random.Random(2023)
    speeds = [0.276 * (1 + 0.12 * draw.gauss(0, 1)) for _ in range(41)]
    hours = [4.0 * (1 + 0.065 * draw.gauss(0, 1)) for _ in range(41)]
    fixes = track(0.276, 42, intervals=[h * 3600 for h in hours])
    # each dive's own speed: the fixes re-laid along the same bearing, as far as that speed takes it
    out, lat, lon = [], 52.0, -48.0
    for k, f in enumerate(fixes):
        out.append(v.Fix(**{**f.__dict__, "lat": lat, "lon": lon}))
        if k < len(speeds):
            under = hours[k] * 3600 - 300.0
            east, north = speeds[k] * under * math.sin(math.radians(20)) + 0.05 * hours[k] * 3600, \
                speeds[k] * under * math.cos(math.radians(20)) - 0.02 * hours[k] * 3600
            lat, lon = (float(x) for x in destination(lat, lon, math.degrees(math.atan2(east, north)),
                                                      math.hypot(east, north)))
    got = v.learn(out, **PRIOR)
    assert got.learned and got.overrun_speed_fraction == 1.0


def test_a_compass_steady_under_each_dives_noise_mostly_keeps_the_plain_median():
    """gsim's compass: 3 deg off, ±1 deg from dive to dive and no drift. The latest dives foretell the next no
    better than the last ten do, so over 200 such gliders the bias flown is mostly the ten's median, and errs
    less than the one weighted toward the latest would."""
    import random
    import statistics

    plain, errs, weighted = 0, [], []
    for seed in range(200):
        draw = random.Random(seed)
        misses = [3.0 + draw.gauss(0, 1) for _ in range(24)]
        got = v.learn(track(0.25, len(misses) + 1, biases=misses), **PRIOR).heading_bias_deg
        plain += got == pytest.approx(statistics.median(misses[-v.WINDOW:]))
        errs.append(abs(got - 3.0))
        weighted.append(abs(v.recent_median(misses[-v.WINDOW:]) - 3.0))
    assert plain > 120 and statistics.mean(errs) < 0.85 * statistics.mean(weighted)
