"""The simulated glider as the engine would see it: dialog logs, fixes, currents, goto files."""
from __future__ import annotations

import math
from datetime import datetime, timezone

import numpy as np
import pytest

from gsim_helpers import fly, glider_spec, log_paths, sim_config
from engine.geo import LocalFrame, distance_m
from engine.gsim.glider import SimulatedGlider, Simulation
from engine.slocum.dialog import parse_log_files
from engine.slocum.goto import format_goto, make_goto

DDMM_3DP_DEG = 0.0005 / 60.0     # half a unit of the log's last printed digit, in degrees
UNIFORM = {"type": "uniform", "u_mps": 0.12, "v_mps": -0.07}


def _glider(sim, root) -> SimulatedGlider:
    return SimulatedGlider.from_config(sim, sim.gliders[0].name, root)


def _advance_to(glider, t_s):
    while glider.next_event_time_s() <= t_s:
        glider.advance(glider.next_event_time_s())
    glider.advance(t_s)


def _surfacing_times(glider, kind):
    return [e.time_s for e in glider.events if e.kind == kind]


def test_logs_parse_back_to_the_recorded_fixes_one_surfacing_per_connection(tmp_path, grays_reef_flow):
    sim = sim_config(glider_spec(flow=grays_reef_flow, gps_noise_m=8))
    glider = fly(sim, tmp_path, 30).gliders[0]
    paths = log_paths(tmp_path)
    parsed = parse_log_files(paths)
    assert parsed.warnings == []
    assert len(glider.surfacings) == len(paths) == len(parsed.surfacings) == 8
    for truth, seen in zip(glider.surfacings, parsed.surfacings):
        assert seen.vehicle == "usf-sam"
        assert seen.log_file == truth.log_file
        assert abs(seen.lat - truth.fix_lat) <= DDMM_3DP_DEG + 1e-12
        assert abs(seen.lon - truth.fix_lon) <= DDMM_3DP_DEG + 1e-12
        assert abs((seen.fix_time - truth.time).total_seconds()) <= 1.0
        assert seen.dialogs >= 2
        assert seen.connection_end is not None and seen.connection_end > seen.connection_start
        if truth.water_vx is None:
            assert seen.depth_averaged_current is None
        else:
            vx, vy = seen.depth_averaged_current
            assert vx == pytest.approx(truth.water_vx, abs=1e-12)
            assert vy == pytest.approx(truth.water_vy, abs=1e-12)
    # the fix is not the truth: GPS noise is there, but a few sigma at most
    errors = [distance_m(r.fix_lat, r.fix_lon, r.true_lat, r.true_lon) for r in glider.surfacings]
    assert 0 < max(errors) < 8 * 5


def test_log_lines_end_in_crlf_and_the_file_grows_during_the_call(tmp_path):
    glider = _glider(sim_config(), tmp_path)
    sizes = []
    while not any(e.kind == "resumed" for e in glider.events):
        events = glider.advance(glider.next_event_time_s())
        if any(e.kind in ("connected", "dialog") for e in events):
            sizes.append(log_paths(tmp_path)[0].stat().st_size)
    assert len(sizes) >= 3 and sizes == sorted(sizes) and len(set(sizes)) == len(sizes)
    data = log_paths(tmp_path)[0].read_bytes()
    assert data.startswith(b"Connection Event: Carrier Detect found.")
    assert data.rstrip(b"\r\n").endswith(b"Connection Event: Carrier Detect lost.")
    assert b"\n" not in data.replace(b"\r\n", b"")          # no bare LF without a file transfer
    name = log_paths(tmp_path)[0].name
    assert name == "usf-sam_20230310T000110_network_net_0.log"   # start + 30 s fix + 40 s call


def test_still_water_glider_reaches_its_waypoint_and_stays_there(tmp_path):
    frame = LocalFrame(31.40, -80.87)
    wlat, wlon = frame.to_latlon(3000.0, 1000.0)
    sim = sim_config(glider_spec(
        gps_noise_m=0, surfacing={"every_min": 60},
        goto={"waypoints": [[float(wlat), float(wlon)]], "num_legs_to_run": -2}))
    glider = fly(sim, tmp_path, 12).gliders[0]
    done = [e for e in glider.events if e.kind == "list_completed"]
    assert len(done) == 1
    after = [r for r in glider.surfacings if r.time_s > done[0].time_s]
    assert len(after) >= 5
    # it climbs from at most 30 m after achieving within 100 m, then drifts (here: not at all)
    climb_m = 30 / 0.15 * glider.speed_mps
    for r in after:
        assert distance_m(r.fix_lat, r.fix_lon, wlat, wlon) < 100 + climb_m
        assert (r.fix_lat, r.fix_lon) == (after[0].fix_lat, after[0].fix_lon)
    parsed = parse_log_files(log_paths(tmp_path))
    last = parsed.surfacings[-1]
    assert last.sensor_value("x_last_wpt_lat") == pytest.approx(wlat, abs=1e-4 / 60)
    assert last.waypoint.lat == pytest.approx(wlat, abs=1e-4 / 60)
    assert "completed" in last.because
    assert _surfacing_times(glider, "hung_up")


def test_uniform_current_moves_the_glider_by_current_times_time_and_it_measures_it(tmp_path):
    base = dict(gps_noise_m=0, surfacing={"every_min": 180, "start_with_surfacing": False})
    still = fly(sim_config(glider_spec(**base)), tmp_path / "still", 20).gliders[0]
    moved = fly(sim_config(glider_spec(flow=UNIFORM, **base)), tmp_path / "moved", 20).gliders[0]
    frame = LocalFrame(31.40, -80.87)
    # the first dive starts at the same place and time and steers by dead reckoning
    # alone, so the runs differ by the drift only
    a, b = still.surfacings[0], moved.surfacings[0]
    assert a.time_s == b.time_s
    dx = float(frame.to_xy(b.true_lat, b.true_lon)[0] - frame.to_xy(a.true_lat, a.true_lon)[0])
    dy = float(frame.to_xy(b.true_lat, b.true_lon)[1] - frame.to_xy(a.true_lat, a.true_lon)[1])
    elapsed = a.time_s - sim_config().start_time_s
    expected = (UNIFORM["u_mps"] * elapsed, UNIFORM["v_mps"] * elapsed)
    assert math.hypot(dx - expected[0], dy - expected[1]) <= 0.01 * math.hypot(*expected)
    # every surfacing's depth-averaged current, as the log prints it, is the current
    parsed = parse_log_files(log_paths(tmp_path / "moved"))
    currents = [s.depth_averaged_current for s in parsed.surfacings]
    assert len(currents) >= 6
    for vx, vy in currents:
        assert abs(vx - UNIFORM["u_mps"]) < 0.01 and abs(vy - UNIFORM["v_mps"]) < 0.01


def test_estimate_with_gps_noise_is_within_a_centimetre_per_second(tmp_path):
    sim = sim_config(glider_spec(flow=UNIFORM, gps_noise_m=10))
    glider = fly(sim, tmp_path, 40).gliders[0]
    measured = [r for r in glider.surfacings if r.true_water_vx is not None]
    assert len(measured) >= 8
    for r in measured:
        # as the glider's frame measures it: its metre east is its start parallel's, 0.2 % short 20 km south,
        # of the current's motion east and of the glider's own (under 1 mm/s)
        assert r.true_water_vx == pytest.approx(UNIFORM["u_mps"], abs=1e-3)
        assert r.true_water_vy == pytest.approx(UNIFORM["v_mps"], abs=1e-9)
        assert abs(r.water_vx - UNIFORM["u_mps"]) < 0.01 and abs(r.water_vy - UNIFORM["v_mps"]) < 0.01


def test_estimate_tracks_the_path_average_of_a_tidal_flow(tmp_path, grays_reef_flow):
    glider = fly(sim_config(glider_spec(flow=grays_reef_flow)), tmp_path, 48).gliders[0]
    measured = [r for r in glider.surfacings if r.true_water_vx is not None]
    spread = max(r.water_vx for r in measured) - min(r.water_vx for r in measured)
    assert spread > 0.1          # the 4-hour average swings with the tide ...
    for r in measured:           # ... and the glider's estimate follows the truth it averaged
        assert abs(r.water_vx - r.true_water_vx) < 0.002 and abs(r.water_vy - r.true_water_vy) < 0.002


def test_current_correction_keeps_the_glider_nearer_its_track(tmp_path):
    frame = LocalFrame(31.40, -80.87)
    wlat, wlon = (float(v) for v in frame.to_latlon(60000.0, 0.0))
    cross = {"type": "uniform", "u_mps": 0.0, "v_mps": 0.15}
    runs = {}
    for corr in (0, 1):
        spec = glider_spec(flow=cross, gps_noise_m=0, current_correction=corr, goto={"waypoints": [[wlat, wlon]]})
        runs[corr] = fly(sim_config(spec), tmp_path / str(corr), 36).gliders[0]
    off_track = {corr: abs(float(frame.to_xy(g.surfacings[-1].true_lat, g.surfacings[-1].true_lon)[1]))
                 for corr, g in runs.items()}
    assert off_track[1] < 0.5 * off_track[0]


def test_same_seed_same_bytes_whatever_the_driver_steps(tmp_path, grays_reef_flow):
    sim = sim_config(glider_spec(flow=grays_reef_flow), seed=42)
    fly(sim, tmp_path / "a", 20)
    # a driver stepping every 7 minutes instead of jumping from event to event
    glider = _glider(sim, tmp_path / "b")
    t = sim.start_time_s
    while t < sim.start_time_s + 20 * 3600:
        t += 420.0
        glider.advance(min(t, sim.start_time_s + 20 * 3600))
    other_seed = fly(sim_config(glider_spec(flow=grays_reef_flow), seed=43), tmp_path / "c", 20)
    a, b, c = (log_paths(tmp_path / x) for x in "abc")
    assert [p.name for p in a] == [p.name for p in b] and len(a) >= 5
    assert [p.read_bytes() for p in a] == [p.read_bytes() for p in b]
    assert [p.read_bytes() for p in a] != [p.read_bytes() for p in c]
    assert other_seed.gliders[0].surfacings[1].fix_lat != glider.surfacings[1].fix_lat


def _goto_text(lat, lon, **kw) -> str:
    return format_goto(make_goto([(lat, lon)], **kw))


def test_goto_file_in_to_glider_is_archived_logged_and_flown(tmp_path):
    frame = LocalFrame(31.40, -80.87)
    new_lat, new_lon = (float(v) for v in frame.to_latlon(0.0, -20000.0))     # 20 km south
    sim = sim_config(glider_spec(gps_noise_m=0))
    glider = _glider(sim, tmp_path)
    _advance_to(glider, sim.start_time_s + 4 * 3600 + 15 * 60)     # on the surface, after the call started
    connected = [e for e in glider.events if e.kind == "connected"][-1]
    to_glider = tmp_path / "usf-sam" / "to-glider"
    (to_glider / "goto_l10.ma").write_text(_goto_text(new_lat, new_lon))
    _advance_to(glider, sim.start_time_s + 13 * 3600)
    assert list(to_glider.iterdir()) == []
    pickup = [e for e in glider.events if e.kind == "file_received"]
    assert len(pickup) == 1 and pickup[0].time_s > connected.time_s
    stamp = datetime.fromtimestamp(math.floor(pickup[0].time_s), tz=timezone.utc)
    archived = tmp_path / "usf-sam" / "archive" / f"{stamp:%Y%m%dT%H%M%S}_goto_l10.ma"
    assert archived.read_text() == _goto_text(new_lat, new_lon)
    parsed = parse_log_files(log_paths(tmp_path))
    assert [f.name for f in parsed.files_sent] == ["goto_l10.ma"]
    assert parsed.files_sent[0].log_file == connected.detail
    assert len(parsed.mafiles_reread) == 1
    before = [s for s in parsed.surfacings if s.log_file < connected.detail]
    after = [s for s in parsed.surfacings if s.log_file > connected.detail]
    assert all(s.waypoint.lat == pytest.approx(31.30, abs=1e-6) for s in before)
    assert after and all(s.waypoint.lat == pytest.approx(new_lat, abs=1e-4 / 60) for s in after)
    assert after[0].sensor_value("c_wpt_lon") == pytest.approx(new_lon, abs=1e-4 / 60)
    # and it went there: about a dive's worth of speed closer
    fix = glider.surfacings
    i = next(k for k, r in enumerate(fix) if r.log_file > connected.detail)
    closer = (distance_m(fix[i - 1].fix_lat, fix[i - 1].fix_lon, new_lat, new_lon)
              - distance_m(fix[i].fix_lat, fix[i].fix_lon, new_lat, new_lon))
    assert closer > 0.9 * glider.speed_mps * 4 * 3600


def test_bad_goto_file_is_archived_but_not_flown(tmp_path):
    sim = sim_config(glider_spec(gps_noise_m=0))
    glider = _glider(sim, tmp_path)
    (tmp_path / "usf-sam" / "to-glider" / "goto_l10.ma").write_text("behavior_name=goto_list\n<start:b_arg>\nnonsense\n")
    _advance_to(glider, sim.start_time_s + 9 * 3600)
    assert [e.kind for e in glider.events if e.kind.startswith("goto_")] == ["goto_rejected"]
    assert len(list((tmp_path / "usf-sam" / "archive").glob("*_goto_l10.ma"))) == 1
    parsed = parse_log_files(log_paths(tmp_path))
    assert [f.name for f in parsed.files_sent] == ["goto_l10.ma"]
    text = log_paths(tmp_path)[0].read_text()
    assert "ERROR behavior goto_list" in text and "keeping the previous waypoint list" in text
    assert all(s.waypoint.lat == pytest.approx(31.30, abs=1e-6) for s in parsed.surfacings)


def test_file_dropped_after_the_pickup_waits_for_the_next_surfacing(tmp_path):
    sim = sim_config(glider_spec(gps_noise_m=0))
    glider = _glider(sim, tmp_path)
    sp = sim.gliders[0].surfacing
    first_pickup = sim.start_time_s + sp.surface_time_s - sp.pickup_before_dive_s
    _advance_to(glider, first_pickup + 1)
    queued = tmp_path / "usf-sam" / "to-glider" / "goto_l10.ma"
    queued.write_text(_goto_text(31.35, -80.80))
    _advance_to(glider, sim.start_time_s + 4 * 3600)      # dived and underwater
    assert queued.exists()
    _advance_to(glider, sim.start_time_s + 5 * 3600)
    assert not queued.exists()
    received = [e for e in glider.events if e.kind == "file_received"]
    assert len(received) == 1 and received[0].time_s > glider.surfacings[1].time_s


def test_every_yos_sets_the_dive_length_from_the_yo_geometry(tmp_path):
    spec = glider_spec(surfacing={"every_min": None, "every_yos": 3},
                       dive={"min_depth_m": 4, "max_depth_m": 24, "vertical_speed_mps": 0.16})
    del spec["surfacing"]["every_min"]
    glider = fly(sim_config(spec), tmp_path, 6).gliders[0]
    dives = _surfacing_times(glider, "dived")
    surfaced = _surfacing_times(glider, "surfaced")[1:]
    expected = (2 * 24 + 2 * 2 * (24 - 4)) / 0.16      # down, 2 more yos, up
    assert surfaced[0] - dives[0] == pytest.approx(expected)
    parsed = parse_log_files(log_paths(tmp_path))
    assert parsed.surfacings[1].sensor_value("m_tot_num_inflections") == 5


def test_simulation_of_two_gliders_keeps_their_folders_apart(tmp_path):
    sim = sim_config(glider_spec(), glider_spec(name="ru29", start=[31.2, -80.5]))
    simulation = fly(sim, tmp_path, 9)
    assert isinstance(simulation, Simulation)
    for g in simulation.gliders:
        parsed = parse_log_files(log_paths(tmp_path, g.name))
        assert {s.vehicle for s in parsed.surfacings} == {g.name}
        assert len(parsed.surfacings) == len(g.surfacings) == 3


def test_driver_can_jump_from_event_to_event_over_a_loitering_dive(tmp_path):
    # a single looped waypoint at the start: the glider circles it, achieving it over and over
    sim = sim_config(glider_spec(goto={"waypoints": [[31.40, -80.87]], "num_legs_to_run": -1}))
    glider = _glider(sim, tmp_path)
    jumps = []
    while glider.next_event_time_s() < sim.start_time_s + 9 * 3600:
        t = glider.next_event_time_s()
        jumps.append(t)
        glider.advance(t)
    underwater_gaps = [b - a for a, b in zip(jumps, jumps[1:]) if b - a > 3000]
    assert len(underwater_gaps) == 2                       # two dives, each one jump
    achieved = [e for e in glider.events if e.kind == "waypoint_achieved"]
    assert len(achieved) > 50 and achieved == sorted(achieved, key=lambda e: e.time_s)
    assert max(distance_m(r.true_lat, r.true_lon, 31.40, -80.87) for r in glider.surfacings) < 300


def test_true_track_passes_through_every_surfacing_and_never_jumps(tmp_path, grays_reef_flow):
    spec = glider_spec(flow=grays_reef_flow, goto={"waypoints": [[31.40, -80.87]], "num_legs_to_run": -2})
    glider = fly(sim_config(spec), tmp_path, 14).gliders[0]      # completes at once: it drifts, parked
    times, lats, lons = glider.true_track()
    assert np.all(np.diff(times) > 0) and np.max(np.diff(times)) <= 60.0 + 1e-6
    steps = distance_m(lats[:-1], lons[:-1], lats[1:], lons[1:])
    assert np.max(steps) < 60.0 * 0.6                               # flow < 0.6 m/s, no teleports
    for r in glider.surfacings:
        lat, lon = glider.true_position(r.time_s)
        assert distance_m(lat, lon, r.true_lat, r.true_lon) < 1e-6
    assert [e.kind for e in glider.events].count("hung_up") == len(glider.surfacings) == 4


def test_a_waypoint_across_the_antimeridian_is_flown_the_short_way(tmp_path):
    # 3 km east of a start 1 km west of 180: the waypoint is in the western hemisphere
    start = (-17.0, 179.99)
    wlat, wlon = (float(c) for c in LocalFrame(*start).to_latlon(3000.0, 0.0))
    assert wlon < -179.0
    sim = sim_config(glider_spec(
        start=list(start), gps_noise_m=0, surfacing={"every_min": 60},
        goto={"waypoints": [[wlat, wlon]], "num_legs_to_run": -2}))
    glider = fly(sim, tmp_path, 4).gliders[0]
    assert [e.kind for e in glider.events].count("list_completed") == 1
    last = glider.surfacings[-1]
    assert -180.0 <= last.fix_lon <= 180.0
    assert distance_m(last.fix_lat, last.fix_lon, wlat, wlon) < 100 + 30 / 0.15 * glider.speed_mps


def test_a_true_ocean_with_holes_is_reported_at_the_next_fix(tmp_path):
    # the field ends 1 km north of the start: a glider heading north flies out of it
    boxed = {"type": "bounded", "lat_min": 31.0, "lat_max": 31.409, "lon_min": -81.5, "lon_max": -80.0,
             "field": {"type": "uniform", "u_mps": 0.1, "v_mps": 0.0}}
    spec = glider_spec(flow=boxed, gps_noise_m=0, goto={"waypoints": [[31.60, -80.87]]})
    glider = fly(sim_config(spec), tmp_path, 5).gliders[0]
    missing = [e for e in glider.events if e.kind == "flow_missing"]
    assert missing and missing[0].time_s == glider.surfacings[1].time_s
    steps = int(missing[0].detail.split()[0])
    assert 150 < steps < 241 and missing[0].detail.endswith("met no flow value (taken as still water)")


def test_the_true_ocean_carries_the_glider_over_the_sphere(tmp_path):
    """A glider 9.5 h at the surface at 60 N in a current toward the NE drifts along its rhumb line: 17 km
    north, where a metre east is 0.5 % more longitude than on its start's parallel (the start's flat frame
    would leave it 24 m west). A route 30 km off its start's parallel ran 0.3 % long east-west before."""
    sim = sim_config(glider_spec(start=[60.0, 5.0], goto={"waypoints": [[60.0, 5.0]]}, gps_noise_m=0,
                                 surfacing={"every_min": 240, "surface_time_min": 600},
                                 flow={"type": "uniform", "u_mps": 0.3, "v_mps": 0.5}))
    glider = _glider(sim, tmp_path)
    t = sim.start_time_s + 9.5 * 3600.0
    _advance_to(glider, t)
    assert not glider.underwater
    lat, lon = glider.true_position(t)
    assert lat == pytest.approx(60.0 + 0.5 * 9.5 * 3600.0 / LocalFrame.m_per_deg_lat, abs=1e-9)
    # on the sphere dlon/dlat = (u / v) sec(lat): the inverse Gudermannian, no frame at all
    gd_inv = lambda deg: math.log(math.tan(math.pi / 4 + math.radians(deg) / 2))   # noqa: E731
    rhumb_lon = 5.0 + math.degrees(0.3 / 0.5 * (gd_inv(lat) - gd_inv(60.0)))
    assert distance_m(lat, lon, lat, rhumb_lon) < 1.0
