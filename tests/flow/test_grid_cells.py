"""A point's grid cell on an evenly spaced axis, found by division, is the cell a binary search finds."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from engine.flow.grid import _cell, even_step


@settings(max_examples=200, deadline=None)
@given(start=st.floats(-400.0, 400.0), step=st.floats(1e-4, 10.0), n=st.integers(3, 500),
       seed=st.integers(0, 2 ** 32 - 1))
def test_division_finds_the_cell_binary_search_finds(start, step, n, seed):
    axis = start + step * np.arange(n)
    assert even_step(axis) is not None
    rng = np.random.default_rng(seed)
    span = axis[-1] - axis[0]
    x = np.concatenate([
        rng.uniform(axis[0] - 0.1 * span, axis[-1] + 0.1 * span, 200),
        axis, np.nextafter(axis, -np.inf), np.nextafter(axis, np.inf),   # on and either side of each point
    ])
    expected = np.clip(np.searchsorted(axis, x, side="right") - 1, 0, n - 2)
    np.testing.assert_array_equal(_cell(axis, x, even_step(axis)), expected)


@settings(max_examples=100, deadline=None)
@given(n=st.integers(3, 300), wobble=st.floats(0.0, 0.24), seed=st.integers(0, 2 ** 32 - 1))
def test_a_nearly_even_axis_finds_the_same_cells(n, wobble, seed):
    rng = np.random.default_rng(seed)
    axis = np.arange(n) + rng.uniform(-wobble, wobble, n) / 2      # each point within wobble/2 of its place
    step = even_step(axis)
    assert step is not None
    x = np.concatenate([rng.uniform(-1.0, n, 300), axis, np.nextafter(axis, -np.inf), np.nextafter(axis, np.inf)])
    expected = np.clip(np.searchsorted(axis, x, side="right") - 1, 0, n - 2)
    np.testing.assert_array_equal(_cell(axis, x, step), expected)


def test_an_uneven_axis_is_searched():
    axis = np.array([0.0, 1.0, 3.0, 7.0])
    assert even_step(axis) is None
    x = np.array([-1.0, 0.5, 1.0, 2.9, 3.0, 6.0, 7.0, 9.0])
    np.testing.assert_array_equal(_cell(axis, x, None), [0, 0, 1, 1, 2, 2, 2, 2])
