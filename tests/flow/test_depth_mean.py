"""The depth average over a glider's band, checked against Gauss quadrature of np.interp (shares no code with it)."""
from __future__ import annotations

import numpy as np
from hypothesis import given, strategies as st

from engine.flow.depth_mean import BandMean, band_mean, value_at


def oracle(depths, values, top, bottom, water_depth=np.inf):
    """The mean of np.interp's profile (constant beyond its ends) through the valid levels, by quadrature."""
    ok = np.isfinite(values)
    if not ok.any():
        return np.nan
    z, f = np.asarray(depths)[ok], np.asarray(values)[ok]
    order = np.argsort(z)
    z, f = z[order], f[order]
    b = min(bottom, water_depth)
    if b < top:
        return np.nan
    if b - top < 1e-6:   # thinner than quadrature resolves (5e-324 m divides its rounding into nonsense)
        return float(np.interp((top + b) / 2, z, f))
    # np.interp's profile is a straight line between the levels (and constant beyond them): 2-point
    # Gauss-Legendre on each piece between the breaks is exact there (scipy's adaptive quad gave the same
    # to 1e-12, a hundred times slower: one call of the profile per point)
    breaks = np.array([top, *(p for p in z if top < p < b), b])
    mid, half = (breaks[1:] + breaks[:-1]) / 2, (breaks[1:] - breaks[:-1]) / 2
    nodes = np.concatenate([mid - half / np.sqrt(3.0), mid + half / np.sqrt(3.0)])
    value = float(np.sum(np.concatenate([half, half]) * np.interp(nodes, z, f)))
    return value / (b - top)


@st.composite
def columns(draw):
    k = draw(st.integers(1, 12))
    gaps = draw(st.lists(st.floats(0.5, 80.0), min_size=k, max_size=k))
    depths = np.cumsum(gaps) - gaps[0] + draw(st.floats(0.0, 5.0))
    values = np.array(draw(st.lists(st.floats(-2.0, 2.0), min_size=k, max_size=k)))
    masked = np.array(draw(st.lists(st.booleans(), min_size=k, max_size=k)))
    values[masked] = np.nan
    top = draw(st.floats(0.0, depths[-1] + 20))
    bottom = top + draw(st.one_of(st.just(0.0), st.floats(0.0, 600.0)))
    water = draw(st.one_of(st.just(np.inf), st.floats(0.5, depths[-1] + 100)))
    flip = draw(st.booleans())
    return depths, values, top, bottom, water, flip


@given(columns())
def test_the_band_mean_is_the_mean_of_the_profile(case):
    depths, values, top, bottom, water, flip = case
    expected = oracle(depths, values, top, bottom, water)
    z, f = (depths[::-1], values[::-1]) if flip else (depths, values)   # bottom-first, as ROMS lists them
    got = band_mean(z, f[:, None], top, bottom, water_depth=np.array([water]))[0]
    if np.isnan(expected):
        assert np.isnan(got)
    else:
        assert abs(got - expected) <= 1e-9 * max(1.0, abs(expected))


@given(st.lists(columns(), min_size=2, max_size=6))
def test_columns_of_one_grid_are_averaged_at_once_as_one_by_one(cases):
    """Many columns with their own depths (s-levels) and water depths, one call: each as if alone."""
    k = min(len(c[0]) for c in cases)
    depths = np.stack([c[0][:k] for c in cases], axis=1)
    values = np.stack([c[1][:k] for c in cases], axis=1)
    water = np.array([c[4] for c in cases])
    top, bottom = cases[0][2], cases[0][3]
    got = band_mean(depths, values, top, bottom, water_depth=water)
    for i in range(len(cases)):
        alone = band_mean(depths[:, i], values[:, i], top, bottom, water_depth=water[i:i + 1])[0]
        np.testing.assert_allclose(got[i], alone, rtol=1e-12, atol=1e-12, equal_nan=True)


def test_an_analytic_profile_whose_mean_is_known():
    """u = 1 - z/100 on levels every 10 m, averaged 0..50 m: exactly 0.75 (linear between levels)."""
    z = np.arange(0.0, 101.0, 10.0)
    assert band_mean(z, (1 - z / 100)[:, None], 0.0, 50.0)[0] == np.float64(0.75)


def test_held_constant_above_the_first_level_and_below_the_last_valid_one():
    z = np.array([10.0, 20.0, 30.0, 40.0])
    f = np.array([1.0, 1.0, 3.0, np.nan])       # 40 m below the bottom
    # 0..10: 1; 10..20: 1; 20..30: mean 2; 30..60: 3 -> (10 + 10 + 20 + 90) / 60
    assert abs(band_mean(z, f[:, None], 0.0, 60.0)[0] - 130.0 / 60.0) < 1e-12
    # the water is 25 m deep: 0..20: 1; 20..25: the profile 1 -> 2, mean 1.5 -> (20 + 7.5) / 25
    assert abs(band_mean(z, f[:, None], 0.0, 60.0, water_depth=np.array([25.0]))[0] - 27.5 / 25) < 1e-12


def test_no_value_in_water_shallower_than_the_band_or_with_no_valid_level():
    z = np.array([0.0, 10.0])
    f = np.array([[0.2, np.nan], [0.4, np.nan]])
    got = band_mean(z, f, 20.0, 30.0, water_depth=np.array([15.0, 100.0]))
    assert np.isnan(got).all()


def test_the_value_at_a_depth():
    z = np.array([0.0, 10.0, 20.0])
    f = np.array([0.0, 1.0, 3.0])[:, None]
    np.testing.assert_allclose([value_at(z, f, d)[0] for d in (-5, 0, 5, 15, 20, 99)], [0, 0, 0.5, 2, 3, 3])


@given(st.lists(columns(), min_size=3, max_size=3), st.booleans())
def test_weights_kept_between_records_give_each_record_s_own_mean(cases, same_mask):
    """BandMean (z-levels: the weights kept while the valid levels stay the same) on two records."""
    k = min(len(c[0]) for c in cases)
    depths = cases[0][0][:k]
    first = np.stack([c[1][:k] for c in cases], axis=1)
    second = first * 0.5 + 0.1 if same_mask else np.stack([c[1][::-1][:k] for c in cases], axis=1)
    top, bottom = cases[1][2], cases[1][3]
    mean = BandMean(depths, top, bottom)
    for record in (first, second, first):
        np.testing.assert_allclose(mean(record), band_mean(depths, record, top, bottom), rtol=1e-12, atol=1e-12,
                                   equal_nan=True)


@given(st.integers(2, 12), st.integers(0, 2**32 - 1), st.floats(0.0, 100.0), st.floats(0.0, 400.0))
def test_a_z_level_grid_of_many_columns_as_each_column_alone(k, seed, top, thick):
    """Shared depths, many columns (the z-level fast path: columns valid from the top down, worked out per
    bottom level), some with holes anywhere: each column as if averaged alone."""
    rng = np.random.default_rng(seed)
    depths = np.cumsum(rng.uniform(0.5, 60.0, k)) - 0.5
    n = 80
    values = rng.uniform(-1, 1, (k, n))
    bottoms = rng.integers(0, k + 1, n)                 # valid down to a bottom level (or none at all)
    values[np.arange(k)[:, None] >= bottoms] = np.nan
    holes = rng.random((k, n)) < 0.15
    holes[:, : n // 2] = False                          # half the columns keep the plain top-down pattern
    values[holes] = np.nan
    got = band_mean(depths, values, top, top + thick)
    alone = [band_mean(depths[:, None], values[:, i:i + 1], top, top + thick)[0] for i in range(n)]
    want = [oracle(depths, values[:, i], top, top + thick) for i in range(n)]
    np.testing.assert_allclose(got, alone, rtol=1e-12, atol=1e-12, equal_nan=True)   # column by column
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9, equal_nan=True)
