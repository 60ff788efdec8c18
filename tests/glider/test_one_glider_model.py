"""One glider model: gsim flies what gplan predicts, and where the two copies used to disagree
there is now one answer, seen from both sides.

The planner's GliderModel is set to exactly the simulated glider (its speed, its time
underwater, its time from fix to dive) and the forecast is the simulator's ocean, with
no GPS noise: what is left between prediction and flight is what the planner cannot
know (the half minute between the glider's last fix and its dive, its climb).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from engine.geo import LocalFrame, bearing_deg, distance_m
from engine.gplan.model import GliderModel, Mission
from engine.gplan.predict import Predictor
from engine.gplan.tracking import plan_genios
from engine.gsim.config import parse_simulation
from engine.gsim.glider import SimulatedGlider
from engine.checks.safety import SafetyRules
from engine.slocum.goto import format_goto, make_goto

START = "2023-03-10T00:00:00Z"
SHELF = {"type": "sum", "fields": [
    {"type": "tide", "major_mps": 0.2, "minor_mps": -0.05, "major_axis_deg": 300, "epoch": START,
     "reference": [31.40, -80.87], "amplitude_gradient_per_km": [-0.00433, 0.0025]},
    {"type": "uniform", "speed_mps": 0.10, "toward_deg": 30}]}
STILL = {"type": "uniform", "u_mps": 0.0, "v_mps": 0.0}
ORIGIN = (31.40, -80.87)
FRAME = LocalFrame(*ORIGIN)
MOORING = Mission("virtual_mooring", ((31.30, -80.1333),), radius_m=500.0)


def at_xy(x, y):
    return tuple(float(c) for c in FRAME.to_latlon(x, y))


def simulated(root, flow, **over):
    spec = {"name": "usf-sam", "start": list(ORIGIN), "surfacing": {"every_min": 240, "surface_time_min": 12},
            "gps_noise_m": 0, "current_correction": 1, "goto": {"waypoints": [[31.30, -80.1333]]}, "flow": flow}
    for key, value in over.items():
        spec[key] = {**spec[key], **value} if isinstance(value, dict) and key != "flow" else value
    sim = parse_simulation({"seed": 1, "start_time": START, "gliders": [spec]})
    return SimulatedGlider.from_config(sim, "usf-sam", root), sim.gliders[0]


def model_of(cfg) -> GliderModel:
    """The planner's model of exactly this simulated glider."""
    sp, dive = cfg.surfacing, cfg.dive
    return GliderModel(speed_mps=dive.horizontal_speed_mps, surfacing_interval_s=dive.underwater_s(sp.every_s),
                       surface_time_s=sp.surface_time_s - sp.gps_fix_delay_s,
                       waypoint_radius_m=cfg.goto.list_when_wpt_dist_m, current_correction=bool(cfg.current_correction))


def advance_until(glider, kind, after_s=-math.inf):
    while True:
        t = glider.next_event_time_s()
        events = glider.advance(t)
        hit = [e for e in events if e.kind == kind and e.time_s > after_s]
        if hit:
            return hit[0]


def upload(root, plan, radius_m=100.0):
    goto = make_goto(plan.waypoints, num_legs_to_run=plan.num_legs_to_run, initial_wpt=0, list_when_wpt_dist_m=radius_m)
    (root / "usf-sam" / "to-glider" / "goto_l10.ma").write_text(format_goto(goto))


def fly_plans(root, flow, surfacings, rules=SafetyRules(), glider_out=None, **over):
    """Plan at each fix, upload, let gsim fly it: [(plan, miss_m, surfaced late by s)]."""
    glider, cfg = simulated(root, flow, **over)
    if glider_out is not None:
        glider_out.append(glider)
    model, out = model_of(cfg), []
    advance_until(glider, "gps_fix")
    for _ in range(surfacings):
        r = glider.surfacings[-1]
        current = None if r.water_vx is None else (r.water_vx, r.water_vy)
        plan = plan_genios((r.fix_lat, r.fix_lon), r.time_s, MOORING, 0, model, cfg.flow, glider_current=current,
                           rules=rules)
        upload(root, plan)
        surfaced = advance_until(glider, "surfaced", r.time_s).time_s
        lat, lon, t = plan.predicted_surfacing
        out.append((plan, float(distance_m(lat, lon, *glider.true_position(t))), surfaced - t))
        advance_until(glider, "gps_fix", surfaced)
    return out


def test_gsim_surfaces_where_gplan_predicted_dive_after_dive(tmp_path):
    flown = fly_plans(tmp_path, SHELF, 5)
    for plan, miss_m, late_s in flown:
        assert late_s == pytest.approx(0.0, abs=1e-6)
        assert miss_m < 5.0
    assert all(not p.warnings or "estimate is unknown" in p.warnings[0] for p, _, _ in flown)


def test_with_six_km_limits_waypoints_achieved_mid_dive_are_flown_as_predicted(tmp_path):
    # a following current: the glider's dead reckoning covers more than 6 km a dive, so it achieves
    # the pulled-in waypoint 1 and flies on for waypoint 2, as the planner predicted
    east = {"type": "uniform", "u_mps": 0.25, "v_mps": -0.03}
    rules = SafetyRules(max_first_waypoint_km=6, max_leg_km=6)
    gliders = []
    flown = fly_plans(tmp_path, east, 4, rules=rules, glider_out=gliders)
    assert all("the glider achieves it mid-dive and heads on for waypoint 2" in p.legs[0].note
               for p, _, _ in flown[1:])
    achieved = [e.detail.split()[0] for e in gliders[0].events if e.kind == "waypoint_achieved"]
    assert achieved.count("0") >= 3 and "1" not in achieved     # waypoint 1 each dive, then on for waypoint 2
    for plan, miss_m, late_s in flown:
        assert late_s == pytest.approx(0.0, abs=1e-6) and miss_m < 5.0


def test_saturation_one_rule_a_cross_current_beating_the_glider_is_stemmed_by_both(tmp_path):
    # 0.35 m/s to the north against a 0.28 m/s glider making for a target to the east-south-east:
    # the line cannot be held; from its second dive on its own estimate saturates its correction
    # too, and both the plan and gsim head square across the line, into the current
    north = {"type": "uniform", "u_mps": 0.0, "v_mps": 0.35}
    flown = fly_plans(tmp_path, north, 3)
    for plan, miss_m, _ in flown[1:]:
        leg = plan.legs[0]
        across = (float(bearing_deg(*leg.start, *MOORING.targets[0])) + 90.0) % 360.0
        assert leg.heading_deg == pytest.approx(across, abs=1.0)
        assert "heading saturated" in leg.note and not leg.feasible
        assert miss_m < 5.0


def _one_step(tmp_path, estimate):
    """gsim and gplan's prediction, each one minute into a dive that starts on its looped waypoint."""
    glider, cfg = simulated(tmp_path, STILL, surfacing={"start_with_surfacing": False},
                            goto={"waypoints": [list(ORIGIN)], "num_legs_to_run": -1})
    glider.estimate = estimate          # as if it had measured this current on an earlier dive
    t0 = glider.next_event_time_s()
    glider.advance(t0 + 60.0)
    flown = FRAME.to_xy(*glider.true_position(t0 + 60.0))
    predict = Predictor(model_of(cfg), None, FRAME, dt_s=60.0)
    _, path = predict.dive(0.0, 0.0, t0, predict.goto([(0.0, 0.0)], -1, 0.0, 0.0, t0), estimate)
    return tuple(map(float, flown)), (float(path.x[1]), float(path.y[1])), cfg.dive.horizontal_speed_mps


def test_on_the_waypoint_both_head_into_the_current_they_allow_for(tmp_path):
    flown, predicted, speed = _one_step(tmp_path / "east", (0.1, 0.0))
    assert flown == pytest.approx((-speed * 60.0, 0.0), abs=1e-6)   # west, into its eastward estimate
    assert predicted == pytest.approx(flown, abs=1e-6)
    flown, predicted, speed = _one_step(tmp_path / "none", None)
    assert flown == pytest.approx((0.0, speed * 60.0), abs=1e-6)    # nothing to allow for: north
    assert predicted == pytest.approx(flown, abs=1e-6)


def test_a_traverse_once_list_completes_mid_dive_in_both_and_the_glider_surfaces(tmp_path):
    w1, w2 = at_xy(1000.0, 0.0), at_xy(2500.0, 0.0)
    glider, cfg = simulated(tmp_path, STILL, gps_noise_m=0, surfacing={"start_with_surfacing": False},
                            goto={"waypoints": [list(w1), list(w2)], "num_legs_to_run": -2})
    t0 = glider.next_event_time_s()
    surfaced = advance_until(glider, "surfaced", t0).time_s
    [done] = [e for e in glider.events if e.kind == "list_completed"]
    predict = Predictor(model_of(cfg), None, FRAME, dt_s=60.0)
    goto = predict.goto([FRAME.to_xy(*w1), FRAME.to_xy(*w2)], -2, 0.0, 0.0, t0)
    flight, path = predict.dive(0.0, 0.0, t0, goto, None)
    # the same completion, at the same moment, in the same place
    assert flight.completed_s == pytest.approx(done.time_s - t0)
    assert [a.index for _, a in flight.achieved] == [0, 1] and flight.goto.completed
    assert distance_m(*at_xy(*path.end), *glider.true_position(done.time_s)) < 1e-3
    # never back to waypoint 1: it stops steering and climbs; gsim knows its depth, the planner surfaces at once
    assert np.all(np.diff(path.x) > 0)
    climb_s = cfg.dive.depth_at(flight.completed_s) / cfg.dive.vertical_speed_mps
    assert surfaced - done.time_s == pytest.approx(climb_s)
    assert path.t[-1] == pytest.approx(done.time_s)


def test_a_dive_reuses_a_known_path_only_where_it_flies_the_same_steps_from_the_same_place():
    # the planner flies its horizon a second time with the finished list and hands each dive the one it designed
    from engine.flow.spec import flow_from_spec
    from engine.utc import parse_utc

    flow = flow_from_spec(SHELF)
    predict = Predictor(GliderModel(speed_mps=0.3, surfacing_interval_s=14400.0, surface_time_s=720.0), flow, FRAME,
                        dt_s=60.0)
    t0 = parse_utc(START).timestamp()
    far = [(20000.0, 5000.0)]
    known = predict.dive(0.0, 0.0, t0, predict.goto(far, -2, 0.0, 0.0, t0), (0.05, 0.02))
    # the same waypoint in a longer list, from the same place: the same steps, so the very same path
    flight, path = predict.dive(0.0, 0.0, t0, predict.goto(far + [(40000.0, 0.0)], -2, 0.0, 0.0, t0), (0.05, 0.02),
                                known=known)
    assert path is known[1] and np.array_equal(flight.water_u, known[0].water_u)
    # the same steps flown from somewhere else: a path of its own
    elsewhere = dataclasses.replace(known[1], x=known[1].x + 50.0)
    _, path = predict.dive(0.0, 0.0, t0, predict.goto(far, -2, 0.0, 0.0, t0), (0.05, 0.02), known=(known[0], elsewhere))
    assert path is not elsewhere and np.array_equal(path.x, known[1].x)
    # another estimate (other headings), another start, another waypoint: each integrated afresh, as without `known`
    for x, waypoints, estimate in ((0.0, far, (0.1, 0.0)), (50.0, far, (0.05, 0.02)),
                                   (0.0, [(20000.0, 6000.0)], (0.05, 0.02))):
        goto = predict.goto(waypoints, -2, x, 0.0, t0)
        flight, path = predict.dive(x, 0.0, t0, goto, estimate, known=known)
        _, fresh = predict.dive(x, 0.0, t0, predict.goto(waypoints, -2, x, 0.0, t0), estimate)
        assert path is not known[1]
        assert np.array_equal(path.x, fresh.x) and np.array_equal(path.y, fresh.y)
        assert not np.array_equal(path.x, known[1].x)
    # a drift: the known one where it starts and ends as this one would, else its own
    drift = predict.drift(0.0, 0.0, t0, 720.0)
    assert predict.drift(0.0, 0.0, t0, 720.0, known=drift) is drift
    assert predict.drift(0.0, 0.0, t0 + 60.0, 720.0, known=drift) is not drift
    assert predict.drift(0.0, 0.0, t0, 600.0, known=drift) is not drift
