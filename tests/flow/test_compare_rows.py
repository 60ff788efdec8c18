"""engine.flow.compare on hand-made fixes: what each row says where the dive or the forecast is missing."""
from __future__ import annotations

import math

import numpy as np
import pytest

from engine.flow.analytic import Bounded, Uniform
from engine.flow.compare import Fix, compare_flow

H = 3600.0
LABELS = {"adcirc": "engine forecast (uniform)", "gliadcirc": "GliADCIRC over engine forecast (uniform)"}


def no_correction(t, lat, lon):
    t = np.asarray(t, dtype=float)
    return np.zeros(t.shape), np.zeros(t.shape)


def run(fixes, model, correction=no_correction, **kw):
    kw.setdefault("warning_mps", 0.3)
    return compare_flow(fixes, model, correction, glider="g", labels=LABELS, coast_angle_deg=kw.pop("coast", None),
                        surface_time_s=600.0, longest_dive_s=10 * H, **kw)


def track(n=4, gap_after=None):
    fixes, t = [], 0.0
    for k in range(n):
        fixes.append(Fix(k + 1, t, 31.0 + 0.01 * k, -80.0, (0.2, 0.1) if k else None))
        t += 4 * H + (20 * H if gap_after == k else 0.0)
    return fixes


def test_surfacings_missed_before_a_fix_leave_its_dive_unknown():
    c = run(track(4, gap_after=1), Uniform(0.1, 0.0))
    assert [r.adcirc.status for r in c.rows] == ["no_dive", "ok", "no_dive", "ok"]
    assert "surfacings missed" in c.rows[2].adcirc.why and "24.0 h after the fix before it" in c.rows[2].adcirc.why
    assert c.rows[2].glider is not None and c.rows[2].gliadcirc.u is None
    assert c.summary.dives == 2


def test_a_dive_partly_off_the_forecast_has_no_mean_and_says_how_much():
    fixes = track(3)
    # The box ends half-way up the last dive (31.01 -> 31.02): its later points are outside.
    c = run(fixes, Bounded(Uniform(0.1, 0.0), 30.0, 31.015, -81.0, -79.0))
    last = c.rows[-1]
    assert last.adcirc.status == "outside" and last.adcirc.u is None
    assert "outside the forecast's domain" in last.adcirc.why and "of the dive's 24 points" in last.adcirc.why
    assert last.gliadcirc.status == "outside"
    assert c.rows[1].adcirc.u == pytest.approx(0.1)
    # The next 12 h at the last fix (31.02), outside the box too: null, with the reason.
    assert all(p.gliadcirc.u is None and p.gliadcirc.status == "outside" for p in c.forecast)


def test_gliadcirc_is_the_model_plus_the_correction_known_before_each_dive():
    seen = []

    def correction(t, lat, lon):
        t = np.asarray(t, dtype=float)
        seen.append(t.max())
        return np.full(t.shape, 0.05), np.zeros(t.shape)

    fixes = track(3)
    c = run(fixes, Uniform(0.1, 0.0), correction)
    assert c.rows[1].gliadcirc.u == pytest.approx(0.15) and c.rows[1].adcirc.u == pytest.approx(0.1)
    # Over the dives it is asked only for times before each dive's fix (never the fix that answers it).
    assert seen[0] < fixes[-1].time_s
    assert [p.time_s for p in c.forecast][:2] == [fixes[-1].time_s, fixes[-1].time_s + 1800.0]
    assert c.forecast[0].gliadcirc.u == pytest.approx(0.15)


def test_gliadcirc_is_read_where_each_dive_went_and_where_the_glider_is_going():
    # a correction that is not the same everywhere (GliADCIRC's local part: a jet the forecast lacks north of 31.015 N)
    def correction(t, lat, lon):
        lat = np.broadcast_to(np.asarray(lat, dtype=float), np.shape(t))
        return np.where(lat > 31.015, 0.2, 0.0), np.zeros(lat.shape)

    fixes = track(3)                      # dives 31.00 -> 31.01 and 31.01 -> 31.02 N
    c = run(fixes, Uniform(0.1, 0.0), correction, track=[(fixes[-1].time_s, 31.02, -80.0),
                                                          (fixes[-1].time_s + 12 * H, 30.9, -80.0)])
    assert c.rows[1].gliadcirc.u == pytest.approx(0.1)              # the first dive never went there
    assert 0.1 < c.rows[2].gliadcirc.u < 0.3                        # the second crossed into it half-way
    assert c.forecast[0].gliadcirc.u == pytest.approx(0.3)          # ahead: in it at the last fix ...
    assert c.forecast[-1].gliadcirc.u == pytest.approx(0.1)         # ... and out of it 12 h on, heading south


def test_without_a_coast_angle_the_components_are_north_and_east():
    c = run(track(2), Uniform(0.1, 0.2))
    assert (c.components.first, c.components.second) == ("north", "east")
    assert (c.rows[1].adcirc.along, c.rows[1].adcirc.cross) == pytest.approx((0.2, 0.1))


def test_along_shore_is_toward_the_coast_angle_and_cross_shore_90_degrees_right_of_it():
    c = run(track(2), Uniform.toward(0.25, 120.0), coast=30.0)
    assert (c.rows[1].adcirc.along, c.rows[1].adcirc.cross) == pytest.approx((0.0, 0.25), abs=1e-9)


@pytest.mark.parametrize("model_mps, threshold, flagged", [(0.35, 0.3, True), (0.2, 0.3, False), (0.35, 0.5, False)])
def test_flagged_only_when_the_glider_and_the_prediction_are_both_faster(model_mps, threshold, flagged):
    fixes = [Fix(1, 0.0, 31.0, -80.0), Fix(2, 4 * H, 31.01, -80.0, (0.4, 0.0))]
    c = run(fixes, Uniform(model_mps, 0.0), warning_mps=threshold)
    assert c.rows[1].warning is flagged and c.summary.warnings == int(flagged)
    assert math.isclose(c.rows[1].gliadcirc.speed, model_mps)


def test_no_surfacing_yet_is_an_empty_comparison():
    c = run([], Uniform(0.1, 0.0))
    assert c.rows == () and c.forecast == () and c.summary.dives == 0
    assert c.to_json()["summary"]["mean_error_mps"]["adcirc"] == {"speed": None, "along": None, "cross": None}
