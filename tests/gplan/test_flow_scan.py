"""The A* scan of a tide plus steady parts, split (U(t) + N(x)), finds what sampling every node at every time finds.

The split scan samples a tide without gradients at one node and a jet or an eddy once; the reference
here samples the whole forecast everywhere at every time (`scan_sampled`, the scan any other forecast
gets). Where a part varies in both, or a sample is not OK, there is nothing to split and the search
samples; its routes are the same either way.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings as hsettings, strategies as st

from engine.flow.spec import flow_from_spec
from engine.glider.energy import SLOCUM
from engine.gplan import astar, flow_scan
from engine.gplan.astar import AstarSettings, _Search
from engine.gplan.flow_scan import probe_times, scan_sampled, scan_split, split_parts

sys.path.insert(0, str(Path(__file__).resolve().parent))
from jet_sea import CENTRE, GLIDER, at  # noqa: E402

SETTINGS = AstarSettings(cells=24, margin_km=15, horizon_days=3, refine=1, optimise_headings=False)


def tide(major, ratio=0.7, axis=30.0, phase=0.0, **more):
    return {"type": "tide", "major_mps": major, "minor_mps": major * ratio, "major_axis_deg": axis,
            "phase_deg": phase, **more}


def jet(peak, toward, off=0.0, width=8_000):
    return {"type": "jet", "center": list(at(90, off)), "toward_deg": toward, "peak_mps": peak, "width_m": width,
            "profile": "gaussian"}


def search_in(spec, bearing=90.0):
    start, target = at(bearing, 20), at(bearing + 180, 20)
    return _Search(start, 0.0, target, 500.0, GLIDER, flow_from_spec(spec), SETTINGS, None, SLOCUM)


def both_scans(search):
    """The split scan (None: nothing to split) and the sampled one, over the search's scan nodes and times."""
    x, y = search._scan_nodes()
    times = search.scan.times
    d = search.scan.d
    parts = split_parts(search.flow.flow, search.frame, x, y, search.t0, probe_times(search.t0, search.t_end))
    split = None if parts is None else scan_split(*parts, x, y, times, d, octants=True)
    return split, scan_sampled(search.flow, x, y, times, d, octants=True)


steady_parts = st.one_of(
    st.builds(jet, st.floats(0.05, 0.8), st.floats(0, 360), st.floats(-15, 15), st.floats(3_000, 20_000)),
    st.builds(lambda speed, core, off: {"type": "rankine_vortex", "center": list(at(0, off)), "core_radius_m": core,
                                        "max_speed_mps": speed},
              st.floats(0.05, 0.6), st.floats(3_000, 15_000), st.floats(-10, 10)),
    st.builds(lambda u, v: {"type": "uniform", "u_mps": u, "v_mps": v}, st.floats(-0.3, 0.3), st.floats(-0.3, 0.3)),
)
uniform_parts = st.builds(tide, st.floats(0.02, 0.5), st.floats(-1, 1), st.floats(0, 360), st.floats(0, 360))


@hsettings(max_examples=25, deadline=None)
@given(tides=st.lists(uniform_parts, min_size=1, max_size=2), steady=st.lists(steady_parts, min_size=1, max_size=2),
       bearing=st.floats(0, 360))
def test_a_tide_plus_steady_parts_is_scanned_as_sampling_everywhere_scans_it(tides, steady, bearing):
    search = search_in({"type": "sum", "fields": tides + steady}, bearing)
    split, sampled = both_scans(search)
    assert split is not None
    close = dict(rel=1e-12, abs=1e-12)
    assert split.largest == pytest.approx(sampled.largest, **close)
    for name in ("along", "toward", "spread", "octants"):
        np.testing.assert_allclose(getattr(split, name), getattr(sampled, name), rtol=1e-12, atol=1e-12, err_msg=name)
    assert search.scan.largest == pytest.approx(sampled.largest, **close)   # and the search took the split one


@pytest.mark.parametrize("spec", [
    pytest.param({"type": "sum", "fields": [tide(0.2, reference=list(CENTRE), amplitude_gradient_per_km=[0.01, 0]),
                                            jet(0.3, 0)]}, id="a tide with gradients"),
    pytest.param({"type": "sum", "fields": [tide(0.2), {"type": "tidal_stream", "field": jet(0.5, 0)}]},
                 id="a tidal stream"),
    pytest.param(tide(0.2), id="one part"),
])
def test_a_forecast_varying_in_both_has_nothing_to_split(spec):
    search = search_in(spec)
    split, sampled = both_scans(search)
    assert split is None
    assert search.scan.largest == sampled.largest
    np.testing.assert_array_equal(search.scan.octants, sampled.octants)


def test_a_part_with_no_value_somewhere_is_not_split():
    """Where a part has no value (a jet bounded by a box smaller than the grid) the whole forecast is zero there,
    not the tide: the sum of the parts would be wrong, so the forecast is sampled."""
    lat, lon = CENTRE
    bounded = {"type": "bounded", "lat_min": lat - 0.1, "lat_max": lat + 0.1, "lon_min": lon - 0.1,
               "lon_max": lon + 0.1, "field": jet(0.3, 0)}
    search = search_in({"type": "sum", "fields": [tide(0.2), bounded]})
    x, y = search._scan_nodes()
    parts = split_parts(search.flow.flow, search.frame, x, y, search.t0, probe_times(search.t0, search.t_end))
    assert parts is not None and len(parts[0]) == len(parts[1]) == 1    # a uniform tide, a steady (boxed) jet ...
    assert scan_split(*parts, x, y, search.scan.times, search.scan.d, octants=True) is None   # ... not summed
    _, sampled = both_scans(search)
    assert search.scan.largest == sampled.largest


def test_the_route_is_the_same_split_or_sampled(monkeypatch):
    """The search across a jet in a tide finds the same route from the split scan as from sampling everywhere."""
    spec = {"type": "sum", "fields": [tide(0.2, 0.75, 0.0), jet(0.3, 0)]}
    split_route = search_in(spec).run()
    monkeypatch.setattr(astar, "split_parts", lambda *a, **k: None)
    sampled_search = search_in(spec)
    assert flow_scan.split_parts(sampled_search.flow.flow, sampled_search.frame, *sampled_search._scan_nodes(),
                                 0.0, probe_times(0.0, sampled_search.t_end)) is not None
    sampled_route = sampled_search.run()
    assert split_route.feasible and sampled_route.feasible
    assert split_route.grid_points == sampled_route.grid_points
    np.testing.assert_allclose([p[2] for p in split_route.points], [p[2] for p in sampled_route.points], rtol=0,
                               atol=1e-6)
