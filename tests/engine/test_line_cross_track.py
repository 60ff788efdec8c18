"""A line of three targets is measured on every leg: the simulator's cross-track error once took only A-B."""
from __future__ import annotations

import numpy as np

from engine.geo import LocalFrame
from engine.gplan.model import Mission
from engine.simulate.virtual import GliderRun, _measure_line

A, B, C = (31.40, -80.90), (31.40, -80.80), (31.50, -80.80)   # B is ~9.5 km east of A, C ~11 km north of B


def _flown(points, step_m=100.0):
    """A glider exactly on the line through `points`, a position every `step_m` metres, one a minute."""
    frame = LocalFrame(*A)
    xy = [np.array(frame.to_xy(*p), dtype=float) for p in points]
    track = [a + (b - a) * u for a, b in zip(xy, xy[1:])
             for u in np.linspace(0.0, 1.0, max(2, int(np.hypot(*(b - a)) // step_m)), endpoint=False)]
    xs, ys = np.array([p[0] for p in track]), np.array([p[1] for p in track])
    lats, lons = frame.to_latlon(xs, ys)
    return np.arange(len(xs)) * 60.0, np.asarray(lats), np.asarray(lons)


def _run() -> GliderRun:
    return GliderRun(name="g", mission="line_control", surfacings=[], uploads=[], track=[],
                     final_distance_m=None, time_to_target_h=None, mean_distance_m=None)


def test_a_glider_on_the_second_leg_is_on_the_line():
    times, lats, lons = _flown([A, B, C])
    run = _run()
    _measure_line(run, Mission(kind="line_control", targets=(A, B, C), radius_m=500.0), times, lats, lons,
                  float(times[0]), float(times[-1]))
    assert run.cross_track_rms_m is not None and run.cross_track_rms_m < 20.0   # on B-C, 5+ km from A-B
    assert run.final_distance_m < 20.0


def test_a_glider_off_every_leg_is_measured_off():
    times, lats, lons = _flown([A, B, C])
    run = _run()
    frame = LocalFrame(*A)
    xs, ys = frame.to_xy(lats, lons)
    lats, lons = frame.to_latlon(np.asarray(xs) + 2000.0, np.asarray(ys))   # 2 km east of the line, all along
    _measure_line(run, Mission(kind="line_control", targets=(A, B, C), radius_m=500.0), times, np.asarray(lats),
                  np.asarray(lons), float(times[0]), float(times[-1]))
    assert run.final_distance_m > 1000.0   # 2 km from B-C, 1.5 km from the way back C-A
