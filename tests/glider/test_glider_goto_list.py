"""The onboard goto_list: achieving, wrapping and stopping like the firmware."""
from __future__ import annotations

import pytest

from engine.geo import LocalFrame
from engine.glider.goto_list import GotoList, WaypointList, WaypointListError

FRAME = LocalFrame(31.4, -80.87)
SQUARE_XY = [(0.0, 1000.0), (1000.0, 1000.0), (1000.0, 0.0), (0.0, 0.0)]
SQUARE = tuple(tuple(float(c) for c in FRAME.to_latlon(x, y)) for x, y in SQUARE_XY)


def _fly_through(goto: GotoList, points) -> list:
    """Visit each point in turn; the achieved waypoints in order."""
    out = []
    for k, (x, y) in enumerate(points):
        a = goto.check(x, y, float(k))
        if a is not None:
            out.append((a.index, a.completed))
    return out


def test_loop_forever_wraps_to_the_first_waypoint():
    goto = GotoList(WaypointList(SQUARE, num_legs_to_run=-1), FRAME, 0, 0, 0.0)
    assert _fly_through(goto, SQUARE_XY * 2) == [(i % 4, False) for i in range(8)]
    assert goto.index == 0 and not goto.completed


def test_traverse_once_stops_at_the_last_waypoint():
    goto = GotoList(WaypointList(SQUARE, num_legs_to_run=-2, initial_wpt=1), FRAME, 0, 0, 0.0)
    assert _fly_through(goto, SQUARE_XY[1:] + SQUARE_XY) == [(1, False), (2, False), (3, True)]
    assert goto.completed and goto.current_latlon == SQUARE[3]


def test_n_legs_stop_after_n_waypoints():
    goto = GotoList(WaypointList(SQUARE, num_legs_to_run=5), FRAME, 0, 0, 0.0)
    assert _fly_through(goto, SQUARE_XY * 2)[-1] == (0, True)
    assert len(_fly_through(goto, SQUARE_XY)) == 0


def test_achieved_only_within_list_when_wpt_dist():
    goto = GotoList(WaypointList(SQUARE, list_when_wpt_dist_m=50), FRAME, 0, 0, 0.0)
    assert goto.check(0.0, 1000.0 - 51.0, 1.0) is None
    assert goto.check(0.0, 1000.0 - 49.0, 2.0).index == 0
    assert goto.last_achieved_latlon == SQUARE[0] and goto.current_since_s == 2.0


def test_initial_wpt_closest_and_one_after_last_achieved():
    goto = GotoList(WaypointList(SQUARE, initial_wpt=-2), FRAME, 990.0, 20.0, 0.0)
    assert goto.index == 2
    goto.check(*SQUARE_XY[2], 1.0)
    goto.load(WaypointList(SQUARE, initial_wpt=-1), 0.0, 0.0, 2.0)
    assert goto.index == 3
    fresh = GotoList(WaypointList(SQUARE, initial_wpt=-1), FRAME, 0, 0, 0.0)
    assert fresh.index == 0      # nothing achieved yet


@pytest.mark.parametrize("kw, words", [
    ({"num_legs_to_run": 0}, "num_legs_to_run"),
    ({"initial_wpt": 4}, "initial_wpt"),
    ({"list_stop_when": 2}, "list_stop_when"),
])
def test_lists_the_simulated_firmware_refuses(kw, words):
    with pytest.raises(WaypointListError, match=words):
        WaypointList(SQUARE, **kw)
