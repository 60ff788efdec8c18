"""GliADCIRC: the forecast plus the low-frequency part of what the glider measured it got wrong."""
from __future__ import annotations

import math

import numpy as np
import pytest

from engine.errors import ConfigError
from engine.flow.analytic import Uniform
from engine.flow.dive_mean import dive_mean, dives
from engine.flow.gliadcirc import GliADCIRC, dive_errors
from engine.flow.spec import flow_from_spec
from engine.flow.tide import M2_PERIOD_S

T0 = 1678406400.0        # 2023-03-10T00:00:00Z
DIVE_S = 4 * 3600.0
SURFACE_S = 720.0
TIDE = {"type": "tide", "major_mps": 0.2, "minor_mps": -0.05, "major_axis_deg": 300, "epoch": T0}


def fixes(n: int, *, lat0=31.3, lon0=-80.13):
    """n fixes a dive apart, moving a little north each time."""
    return [{"id": i + 1, "fix_time": T0 + i * (DIVE_S + SURFACE_S), "lat": lat0 + 0.01 * i, "lon": lon0}
            for i in range(n)]


def estimates(rows, values):
    """One glider estimate per fix after the first: values[k] is the (u, v) of the dive ending at fix k+1."""
    return [{"surfacing_id": f["id"], "time": f["fix_time"], "lat": f["lat"], "lon": f["lon"],
             "u_mps": u, "v_mps": v} for f, (u, v) in zip(rows[1:], values)]


def learned(model, values, **settings):
    rows = fixes(len(values) + 1)
    return GliADCIRC(model, **settings).update(estimates(rows, values), rows, surface_time_s=SURFACE_S), rows


def test_the_spec_builds_a_gliadcirc_around_any_forecast():
    field = flow_from_spec({"type": "gliadcirc", "model": {"type": "uniform", "u_mps": 0.1, "v_mps": 0.0}})
    assert isinstance(field, GliADCIRC) and field.model == Uniform(0.1, 0.0)
    assert field.correction_at(T0) == (0.0, 0.0)          # nothing learned yet: the field is the forecast
    assert field.velocity(31.3, -80.1, T0).u == pytest.approx(0.1)
    with pytest.raises(ConfigError) as err:
        flow_from_spec({"type": "gliadcirc", "model": {"type": "uniform", "u": 0, "v": 0}, "window_h": 0})
    assert str(err.value) == "flow.window_h: must be > 0, got 0"


def test_a_residual_the_forecast_lacks_is_learned_from_the_first_dive_and_fades_ahead():
    field, rows = learned(Uniform(0.0, 0.0), [(0.05, 0.087)])
    end = rows[-1]["fix_time"]
    assert field.correction_at(end - 1) == (0.0, 0.0)     # before the dive ended it was not known
    assert field.correction_at(end) == pytest.approx((0.05, 0.087))
    du, dv = field.correction_at(end + 48 * 3600.0)       # the stated decay: e-folding 48 h
    assert (du, dv) == pytest.approx((0.05 / math.e, 0.087 / math.e))
    s = field.velocity(np.array([31.3, 31.4]), np.array([-80.1, -80.2]), end)
    assert s.u == pytest.approx([0.05, 0.05]) and s.v == pytest.approx([0.087, 0.087])


def test_the_residual_is_estimate_minus_the_forecast_averaged_over_the_same_dive():
    tide = flow_from_spec(TIDE)
    rows = fixes(2)
    (dive,) = dives(estimates(rows, [(0.0, 0.0)]), rows, surface_time_s=SURFACE_S)
    mean = dive_mean(tide, dive)
    glider = (mean[0] + 0.1, mean[1] - 0.05)              # the truth: the tide plus a steady residual
    field = GliADCIRC(tide).update(estimates(rows, [glider]), rows, surface_time_s=SURFACE_S)
    assert field.correction_at(rows[-1]["fix_time"]) == pytest.approx((0.1, -0.05))


def test_bad_estimates_are_not_used_and_say_why():
    values = [(0.05, 0.08), (0.0, 0.0), (2.5, 0.0), (0.9, 0.8), (0.05, 0.09)]
    field, rows = learned(Uniform(0.0, 0.0), values, window_h=48)
    why = {r.surfacing_id: r.why for r in field.residuals if not r.used}
    assert set(why) == {3, 4, 5}
    assert "first estimate" in why[3] and "faster than" in why[4] and "outlier" in why[5]
    assert field.correction_at(rows[-1]["fix_time"]) == pytest.approx((0.05, 0.085))   # the two good dives


def test_two_dives_in_a_row_saying_the_same_new_thing_are_a_change_not_outliers():
    field, rows = learned(Uniform(0.0, 0.0), [(0.05, 0.08), (0.05, 0.08), (0.5, 0.0), (0.52, 0.0)])
    assert all(r.used for r in field.residuals)
    assert field.correction_at(rows[-1]["fix_time"]) == pytest.approx((0.51, 0.0))


def test_a_missing_estimate_or_a_gap_gives_no_dive():
    rows = fixes(4)
    rows[3]["fix_time"] += 3 * DIVE_S                     # surfacings missed before the last fix
    found = dives(estimates(rows, [(0.1, 0.0), (0.1, 0.0), (0.1, 0.0)])[1:], rows, surface_time_s=SURFACE_S,
                  longest_dive_s=2 * (DIVE_S + SURFACE_S))
    assert [d.surfacing_id for d in found] == [3]         # fix 2 had no estimate; fix 4's dive is unknown


def late_tide(n: int, **settings):
    """The forecast's tide 1.5 h early: what GliADCIRC makes of n dives the glider flew in the true (late) tide."""
    tide = flow_from_spec(TIDE)
    late = flow_from_spec({**TIDE, "phase_deg": 1.5 * 3600 / M2_PERIOD_S * 360})
    rows = fixes(n + 1)
    found = dives(estimates(rows, [(0.0, 0.0)] * n), rows, surface_time_s=SURFACE_S)
    values = [dive_mean(late, d) for d in found]
    return GliADCIRC(tide, **settings).update(estimates(rows, values), rows, surface_time_s=SURFACE_S)


def test_without_the_tide_fit_a_late_tide_is_averaged_out_not_chased():
    """The dives' residuals turn with the tide; their M2-period mean does not."""
    field = late_tide(9, tide_fit_h=None)
    residual = max(math.hypot(*r.residual) for r in field.residuals)
    later = [math.hypot(*field.correction_at(r.time_s)) for r in field.residuals[3:]]
    assert residual > 0.05 and max(later) < 0.25 * residual
    errors = dive_errors(field)
    assert errors["dives"] == 9


def test_the_tide_fit_learns_a_late_tide():
    """Six dives over an M2 period and more: the residuals' M2 harmonic is fitted, and the next dives are right."""
    field = late_tide(16)
    errors = dive_errors(field)
    assert min(errors["lower_pct"]) > 20                     # over all 16 dives, the six it learns from included
    largest = max(math.hypot(*r.residual) for r in field.residuals)
    assert largest > 0.05
    for r in field.residuals[8:]:                            # each dive's error, as known when it began
        f = np.linspace(r.start_s, r.time_s, 24, endpoint=False)
        du, dv = field.correction_at(f)
        assert math.hypot(r.residual[0] - du.mean(), r.residual[1] - dv.mean()) < 0.1 * largest


def test_a_forecast_tide_four_times_too_strong_is_learned_not_thrown_away_as_outliers():
    """Its residuals swing 0.5 m/s with the tide: a forecast may be wrong by as much as it says."""
    strong = flow_from_spec({**TIDE, "major_mps": 0.8, "minor_mps": -0.2})
    true = flow_from_spec(TIDE)
    rows = fixes(13)
    found = dives(estimates(rows, [(0.0, 0.0)] * 12), rows, surface_time_s=SURFACE_S)
    field = GliADCIRC(strong).update(estimates(rows, [dive_mean(true, d) for d in found]), rows,
                                     surface_time_s=SURFACE_S)
    assert max(math.hypot(*r.residual) for r in field.residuals) > 0.4
    assert all(r.used for r in field.residuals)
    last = field.residuals[-1]
    f = np.linspace(last.start_s, last.time_s, 24, endpoint=False)
    du, dv = field.correction_at(f)
    assert math.hypot(last.residual[0] - du.mean(), last.residual[1] - dv.mean()) < 0.05   # the last dive, foreseen


def test_gliadcirc_lowers_the_dive_averaged_error_of_a_forecast_missing_a_residual():
    field, _ = learned(Uniform(0.0, 0.0), [(0.05, 0.087)] * 6)
    errors = dive_errors(field, along_deg=30)
    assert errors["forecast_rms_mps"][0] == pytest.approx(0.1, abs=1e-3)     # along-shore: the whole residual
    assert errors["gliadcirc_rms_mps"][0] < 0.05                            # only the first dive missed it
    assert errors["lower_pct"][0] > 50


def test_the_demo_adcirc_file_is_written_on_first_use_and_kept_while_its_settings_match(tmp_path):
    target = tmp_path / "demo" / "fort.64.nc"
    spec = {"type": "gliadcirc", "model": {
        "type": "adcirc", "files": [str(target)],
        "demo": {"flow": {"type": "uniform", "u_mps": 0.1, "v_mps": 0.0}, "start": "2023-03-10T00:00:00Z",
                 "hours": 1, "coast_spacing_km": 10}}}
    field = flow_from_spec(spec)
    assert target.is_file() and isinstance(field, GliADCIRC)
    assert field.model.velocity(31.3, -80.13, T0 + 600).u == pytest.approx(0.1)
    assert field.forecast is not None and field.forecast.covers(T0 + 1800)   # the gate sees the forecast's life
    written = target.stat().st_mtime_ns
    flow_from_spec(spec)
    assert target.stat().st_mtime_ns == written                                # the same settings: kept
    spec["model"]["demo"]["flow"]["u_mps"] = 0.2
    assert flow_from_spec(spec).model.velocity(31.3, -80.13, T0 + 600).u == pytest.approx(0.2)   # changed: rewritten


def test_the_shipped_ocean_without_its_demo_file_is_the_flow_the_file_was_written_from():
    from engine.config import load_config
    from engine.flow.spec import analytic_twin
    from tests_paths import CONFIG_DIR

    config = load_config(CONFIG_DIR / "sim-grays-reef-mooring.yaml")
    truth = config.simulation.gliders[0]
    twin = flow_from_spec(analytic_twin(truth.flow_spec))
    lat, lon = np.full(5, 31.3), np.full(5, -80.13)
    t = T0 + np.linspace(3600, 200 * 3600, 5)
    a, b = truth.flow.velocity(lat, lon, t), twin.velocity(lat, lon, t)
    assert "adcirc" not in str(analytic_twin(truth.flow_spec))
    assert np.abs(a.u - b.u).max() < 0.005 and np.abs(a.v - b.v).max() < 0.005   # the mesh's interpolation only


def compass_biased_line(bias_deg: float, flow=(0.1, 0.0), speed=0.28, legs=(1, 1, 1, -1, -1, -1, 1, 1, 1)):
    """Fixes and estimates of a glider flying north and south along a line (one dive per entry of `legs`) in a
    steady `flow`, its compass reading `bias_deg` anticlockwise of where it truly goes: its estimate (what its
    dead reckoning cannot explain) is the flow plus the part of its own motion the compass hides."""
    from engine.geo import LocalFrame

    b = math.radians(bias_deg)
    frame = LocalFrame(31.3, -80.13)
    x = y = 0.0
    rows, values = [], []
    for k, leg in enumerate((0, *legs)):
        if k:
            wx, wy = 0.0, leg * speed                                 # what it believes it flew through the water
            tx, ty = (wx * math.cos(b) + wy * math.sin(b), -wx * math.sin(b) + wy * math.cos(b))  # truly: b clockwise
            x, y = x + (tx + flow[0]) * DIVE_S, y + (ty + flow[1]) * DIVE_S
            values.append((flow[0] + tx - wx, flow[1] + ty - wy))
        lat, lon = frame.to_latlon(x, y)
        rows.append({"id": k + 1, "fix_time": T0 + k * (DIVE_S + SURFACE_S), "lat": float(lat), "lon": float(lon)})
    return rows, estimates(rows, values)


def test_a_compass_error_is_learned_as_the_gliders_not_as_a_current_that_turns_with_its_heading():
    # a perfect forecast, a 3 deg compass error: the estimates carry 0.015 m/s across the glider's
    # heading, eastward going north and westward going south
    rows, found = compass_biased_line(3.0)
    model = Uniform(0.1, 0.0)
    field = GliADCIRC(model).update(found, rows, surface_time_s=SURFACE_S, speed_mps=0.28)
    assert field.compass_error_deg == pytest.approx(3.0, abs=0.5)   # held a little toward none by its prior
    assert field.describe()["compass_error_deg"] == round(field.compass_error_deg, 2)
    # the current is the forecast's: nothing of the compass in it
    assert math.hypot(*field.correction_at(rows[-1]["fix_time"])) < 0.002
    # without the glider's speed it is not fitted: the correction holds the compass error as a current,
    # the mean of its eastward and westward parts over the dives fitted (wrong for either heading)
    blind = GliADCIRC(model).update(found, rows, surface_time_s=SURFACE_S)
    assert blind.compass_error_deg == 0.0
    assert math.hypot(*blind.correction_at(rows[-1]["fix_time"])) > 0.004


def test_dives_all_on_one_heading_leave_a_compass_error_in_the_current_they_cannot_tell_it_from():
    # going north only, a compass error and a steady eastward residual look the same: the fit leaves it
    # to the residual (which then foretells the next dive north as well)
    rows, found = compass_biased_line(3.0, legs=(1,) * 4)
    field = GliADCIRC(Uniform(0.1, 0.0)).update(found, rows, surface_time_s=SURFACE_S, speed_mps=0.28)
    assert abs(field.compass_error_deg) < 1.0
    du, dv = field.correction_at(rows[-1]["fix_time"])
    assert du + math.radians(field.compass_error_deg) * 0.28 == pytest.approx(0.28 * math.sin(math.radians(3.0)), abs=0.002)


def across_a_jet(legs: int = 12, step_m: float = 4000.0, peak: float = 0.15, width_m: float = 3000.0):
    """A glider going east and west along a 16 km line whose middle a northward jet crosses, the forecast a steady
    0.05 m/s east without the jet: its fixes, its estimates (the truth's mean over each dive) and the truth."""
    from engine.geo import LocalFrame

    frame = LocalFrame(31.3, -80.13)
    centre = frame.to_latlon(8000.0, 0.0)
    truth = flow_from_spec({"type": "sum", "fields": [
        {"type": "uniform", "u_mps": 0.05, "v_mps": 0.0},
        {"type": "jet", "center": [float(centre[0]), float(centre[1])], "toward_deg": 0,
         "peak_mps": peak, "width_m": width_m}]})
    xs = [step_m * min(k % 8, 8 - k % 8) for k in range(legs + 1)]          # 0, 4, 8, 12, 16, 12, 8, 4, 0, 4, ...
    rows = []
    for k, x in enumerate(xs):
        lat, lon = frame.to_latlon(x, 0.0)
        rows.append({"id": k + 1, "fix_time": T0 + k * (DIVE_S + SURFACE_S), "lat": float(lat), "lon": float(lon)})
    found = dives(estimates(rows, [(0.0, 0.0)] * legs), rows, surface_time_s=SURFACE_S)
    return rows, estimates(rows, [dive_mean(truth, d) for d in found]), truth, frame


def test_a_jet_the_forecast_lacks_is_learned_where_the_glider_crossed_it_not_spread_along_the_line():
    # every leg crosses the jet: a correction the same everywhere holds its mean over the line, too weak in the
    # jet and a current that is not there at the ends of the line, where the glider turns
    rows, found, truth, frame = across_a_jet()
    field = GliADCIRC(Uniform(0.05, 0.0)).update(found, rows, surface_time_s=SURFACE_S)
    t = rows[-1]["fix_time"]
    lat, lon = frame.to_latlon(np.array([8000.0, 0.0, 16000.0]), np.zeros(3))
    jet, west_end, east_end = field.velocity(lat, lon, t).v
    assert jet > 0.09                                    # the jet's 0.15 peak, as 4 km dives across it see it
    assert abs(west_end) < 0.02 and abs(east_end) < 0.02   # the truth there: under 0.001
    assert jet - max(west_end, east_end) > 0.08
    # far from every dive the correction is the fit's alone (the same everywhere)
    far = frame.to_latlon(8000.0, 40000.0)
    assert field.velocity(*far, t).v == pytest.approx(field.correction_at(t)[1], abs=1e-4)
    # local_km: null is the correction as it was, the same everywhere
    uniform = GliADCIRC(Uniform(0.05, 0.0), local_km=None).update(found, rows, surface_time_s=SURFACE_S)
    assert uniform.velocity(lat, lon, t).v == pytest.approx(np.full(3, uniform.correction_at(t)[1]))
    # and the dives were foretold better than by the uniform correction (each as known before it began)
    assert math.hypot(*dive_errors(field)["gliadcirc_rms_mps"]) < math.hypot(*dive_errors(uniform)["gliadcirc_rms_mps"])


def test_a_glider_noise_that_no_other_pass_foretells_leaves_the_correction_the_same_everywhere():
    # the same line without the jet, each estimate off by a random 0.02 m/s: the dives of other passes do not
    # foretell it, so there is no local part and the correction is the fit's, as with it off
    rows, found, _, frame = across_a_jet(peak=0.0)
    noise = np.random.default_rng(7).normal(0.0, 0.02, (len(found), 2))
    noisy = [{**e, "u_mps": e["u_mps"] + du, "v_mps": e["v_mps"] + dv} for e, (du, dv) in zip(found, noise)]
    field = GliADCIRC(Uniform(0.05, 0.0)).update(noisy, rows, surface_time_s=SURFACE_S)
    uniform = GliADCIRC(Uniform(0.05, 0.0), local_km=None).update(noisy, rows, surface_time_s=SURFACE_S)
    t = rows[-1]["fix_time"]
    lat, lon = frame.to_latlon(np.linspace(0.0, 16000.0, 9), np.zeros(9))
    assert field.velocity(lat, lon, t).u == pytest.approx(uniform.velocity(lat, lon, t).u, abs=0.005)
    assert field.velocity(lat, lon, t).v == pytest.approx(uniform.velocity(lat, lon, t).v, abs=0.005)
