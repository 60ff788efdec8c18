"""The A* search's compiled inner loops (engine/gplan/kernels.py) against numpy doing the same by its own rules.

The kernels replaced numpy array code and keep its arithmetic, so that a route stays the same to the bit: these
hold the parts where that is least obvious to numpy itself, over generated inputs.
"""
import numpy as np
from hypothesis import given, settings, strategies as st

from engine.gplan import kernels
from engine.gplan.astar import _Progress

finite = st.floats(min_value=1e-6, max_value=1e6, allow_nan=False, allow_infinity=False)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.lists(finite, min_size=1, max_size=40), min_size=1, max_size=6))
def test_an_edges_pieces_are_summed_as_numpy_sums_a_segment(segments):
    """np.add.reduceat adds a segment's first element to numpy's pairwise sum of the rest: so must the steady
    flow's edge times, to the bit."""
    flat = np.array([x for seg in segments for x in seg])
    first = np.cumsum([0] + [len(seg) for seg in segments[:-1]])
    expected = np.add.reduceat(flat, first)
    got = [kernels._sum_as_numpy(flat, int(a), len(seg)) for a, seg in zip(first, segments)]
    assert np.array_equal(np.array(got), expected)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(min_value=1e-3, max_value=2.0), min_size=3, max_size=60),
       st.integers(min_value=1, max_value=4), st.data())
def test_the_soonest_arrival_is_where_the_made_good_table_says(rates, rows, data):
    """_Progress.soonest is a lookup in piecewise-linear tables (time -> made good -> time): against np.interp
    on the same tables, from any time in the scan and beyond it, for any distance."""
    rng = np.random.default_rng(len(rates) * 7 + rows)
    times = 1.7e9 + 1800.0 * np.arange(len(rates) + 1)
    rate = np.array([np.roll(rates, r) for r in range(rows)]) * rng.uniform(0.5, 2.0, (rows, 1))
    tail = rng.uniform(0.3, 1.0, rows)
    progress = _Progress(times, rate, tail, 5e5)
    row = np.array(data.draw(st.lists(st.integers(0, rows - 1), min_size=1, max_size=20)))
    t = times[0] + np.array(data.draw(st.lists(st.floats(0.0, 1800.0 * (len(rates) + 3)), min_size=row.size,
                                               max_size=row.size)))
    distance = np.array(data.draw(st.lists(st.floats(0.0, 4e5), min_size=row.size, max_size=row.size)))
    got = progress.soonest(row, t, distance)
    for r, a, d, g in zip(row, t, distance, got):
        made = np.interp(a - times[0], progress.at[r], progress.made[r])
        expected = times[0] + np.interp(made + d, progress.made[r], progress.at[r])
        assert abs(g - expected) <= 1e-6 * max(1.0, expected - times[0])
        assert g >= a - 1e-6      # never sooner than now
