"""A forecast has a life: cycles joined on one time axis, a watched folder, its issue time and span."""
from __future__ import annotations

import os
import time
from datetime import datetime, timedelta, timezone

import numpy as np
import pytest

from engine.flow.adcirc import read_adcirc
from engine.flow.base import FlowStatus
from engine.flow.folder import NoForecast
from engine.flow.forecast import current_field
from engine.flow.spec import flow_from_spec
from tests.flow.forecast_files import box_mesh, write_cycle

T0 = datetime(2023, 3, 10, tzinfo=timezone.utc)
H = 3600.0


@pytest.fixture(scope="module")
def mesh():
    return box_mesh(31.4, -80.9)


def at(field, hours_after_t0, lat=31.4, lon=-80.9):
    s = field.velocity(lat, lon, T0.timestamp() + hours_after_t0 * H)
    return float(s.u), float(s.v), int(s.status)


def test_cycles_join_on_one_time_axis_and_the_newest_wins_where_they_overlap(tmp_path, mesh):
    old = write_cycle(tmp_path / "old.nc", mesh, T0, 24, 0.1, 0.0)
    new = write_cycle(tmp_path / "new.nc", mesh, T0 + timedelta(hours=12), 24, 0.0, 0.2)
    field = read_adcirc([new, old])          # the order given does not matter: the issue times do
    f = field.forecast
    assert f.issued == T0 + timedelta(hours=12)
    assert (f.valid_from_s, f.valid_until_s) == (T0.timestamp(), T0.timestamp() + 36 * H)
    assert at(field, 6) == pytest.approx((0.1, 0.0, 0))
    assert at(field, 12) == pytest.approx((0.0, 0.2, 0))       # the newer cycle from its first record on
    assert at(field, 20) == pytest.approx((0.0, 0.2, 0))       # where both have records: the newer
    assert at(field, 11.75) == pytest.approx((0.05, 0.1, 0))   # the older's last record, then the newer's
    assert at(field, 36.5)[2] == FlowStatus.OUT_OF_TIME
    assert np.isnan(at(field, -1)[0])


def test_a_missing_cycle_leaves_a_hole_not_a_blend_across_it(tmp_path, mesh):
    a = write_cycle(tmp_path / "a.nc", mesh, T0, 6, 0.1, 0.0)
    b = write_cycle(tmp_path / "b.nc", mesh, T0 + timedelta(hours=18), 6, 0.3, 0.0)
    field = read_adcirc([a, b])
    assert at(field, 5)[2] == FlowStatus.OK and at(field, 19)[2] == FlowStatus.OK
    assert at(field, 12)[2] == FlowStatus.NO_DATA


def test_the_engine_picks_up_a_new_cycle_from_the_folder_without_a_restart(tmp_path, mesh):
    folder = tmp_path / "forecasts"
    folder.mkdir()
    flow = flow_from_spec({"type": "adcirc", "folder": str(folder)})
    first = current_field(flow)
    assert isinstance(first, NoForecast) and "no file matching *.nc" in first.problem
    assert at(flow, 1)[2] == FlowStatus.NO_DATA

    write_cycle(folder / "cycle1.nc", mesh, T0, 24, 0.1, 0.0)
    now = current_field(flow)
    assert now.forecast.issued == T0 and at(now, 13) == pytest.approx((0.1, 0.0, 0))
    assert current_field(flow) is now                        # nothing changed: the same field, not re-read

    (folder / "cycle2.nc").write_bytes(b"CDF\x01 half written")   # a cycle still arriving
    assert current_field(flow) is now and "cycle2.nc" in flow.problem

    write_cycle(folder / "cycle2.nc", mesh, T0 + timedelta(hours=12), 24, 0.0, 0.2)
    later = time.time() + 5
    os.utime(folder / "cycle2.nc", (later, later))
    newest = current_field(flow)
    assert newest is not now and flow.problem is None
    assert newest.forecast.issued == T0 + timedelta(hours=12)
    assert at(flow, 13) == pytest.approx((0.0, 0.2, 0))     # the watcher answers with the newest cycle
    assert at(flow, 6) == pytest.approx((0.1, 0.0, 0))      # and the older one's past


def test_configuration_mistakes_name_the_setting(tmp_path, shared_data):
    from engine.errors import ConfigError

    cases = [
        ({"type": "adcirc", "files": [str(tmp_path / "nope.nc")]}, "flow.files[0]: ", "no such file"),
        ({"type": "adcirc", "folder": str(tmp_path / "none")}, "flow.folder: ", "no such folder"),
        ({"type": "adcirc", "files": [str(shared_data / "adcirc/shinnecock_inlet/fort.67.nc")],
          "region": {"lat_min": 10, "lat_max": 11, "lon_min": -72.6, "lon_max": -72.4}},
         "flow.region: ", "no part of the mesh lies in the region"),
        ({"type": "grid", "files": [str(shared_data / "adcirc/shinnecock_inlet/fort.67.nc")]},
         "flow.files[0]: ", "not a regular grid"),
    ]
    for spec, where, says in cases:
        with pytest.raises(ConfigError) as err:
            flow_from_spec(spec)
        lines = str(err.value).splitlines()
        assert len(lines) == 1 and lines[0].startswith(where) and says in lines[0], lines


def test_a_forecast_inside_a_sum_still_says_which_it_is(tmp_path, mesh):
    cycle = write_cycle(tmp_path / "c.nc", mesh, T0, 12, 0.1, 0.0)
    flow = flow_from_spec({"type": "sum", "fields": [{"type": "adcirc", "files": [str(cycle)]},
                                                      {"type": "uniform", "u": 0.0, "v": 0.05}]})
    assert flow.forecast.issued == T0
    s = flow.velocity(31.4, -80.9, T0.timestamp() + 3600)
    assert (float(s.u), float(s.v)) == pytest.approx((0.1, 0.05)) and s.forecast is flow.forecast
