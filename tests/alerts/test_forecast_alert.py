"""The `engine` alert when the forecast grows older than the gate allows because its fetch keeps failing.

A real engine on a clock the test moves, its flow GliADCIRC over a 3-D model fetched from
a real OPeNDAP server on 127.0.0.1 (tests/flow/opendap_server.py). The server serves the
CMEMS clip (issued 2025-02-06 00:00Z), then is stopped: the fetches fail, the last good
cycle stays in the folder and is planned on until it is older than max_forecast_age_h
(72 h: 2025-02-09 00:00Z); then the pilot is called, told since when the fetch fails and
why. The server comes back on its address with the next cycle and the alert clears.
The fetches are the ones the schedule would make, called at the moved clock's times
instead of hours apart.
"""
from __future__ import annotations

import logging
from datetime import datetime, timedelta, timezone

import numpy as np
import xarray as xr
import yaml

from engine.config import load_config
from engine.run.loop import Engine
from tests.alerts.conftest import WAIT_S, free_port, wait_until
from tests.flow.opendap_server import opendap_server

CMEMS = "ocean3d/cmt_dataset_french_coast.nc"
BAY = {"lat_min": 45.5, "lat_max": 47.8, "lon_min": -5.0, "lon_max": -1.5}


def served(path, shift_h: float = 0.0):
    ds = xr.open_dataset(path, mask_and_scale=False, decode_times=False)
    if shift_h:      # the next cycle: the same fields, its records (hours since 1950) later
        ds = ds.assign_coords(time=ds.time.copy(data=ds.time.values + np.float32(shift_h)))
    return ds


def fetch_log(caplog) -> list[str]:
    return [r.levelname for r in caplog.records if r.name == "genios.flow.fetch"]


def test_a_forecast_grown_too_old_while_its_fetch_fails_calls_the_pilot_and_clears(
        shared_data, site, webhook_server, tmp_path, caplog):
    port = free_port()
    folder = tmp_path / "ocean"
    folder.mkdir()
    model = {"type": "ocean_model", "folder": str(folder), "depth_m": [0, 30], "region": BAY,
             "source": {"opendap": f"http://127.0.0.1:{port}/datasets/cmems/opendap"}, "refresh_h": 6}
    site.write_config(flow={"type": "gliadcirc", "model": model}, safety={"max_forecast_age_h": 72})
    data = yaml.safe_load(site.config.read_text())
    data["alerts"] = {"channels": [webhook_server.channel()]}
    site.config.write_text(yaml.safe_dump(data, sort_keys=False))
    config = load_config(site.config)
    now = [datetime(2025, 2, 8, 6, 0, tzinfo=timezone.utc)]
    fetched = config.gliders[0].flow.model
    fetched.clock = lambda: now[0].timestamp()          # the fetch takes "now" from the engine's clock
    fetcher = fetched.fetcher
    engine = Engine(config, clock=lambda: now[0]).open()
    caplog.set_level(logging.INFO, logger="genios.flow.fetch")
    try:
        with opendap_server({"cmems": served(shared_data / CMEMS)}, port=port):
            engine.run_once()                            # the first look starts the fetch in the background
            wait_until(lambda: fetcher.last_good is not None, what="the first fetch")
        good = fetcher.last_good
        assert good.name == "ocean-20250206T0000Z.nc"
        engine.run_once()
        for hours in (6, 6, 6):                          # the server is down at every refresh, to 02-09 00:00Z
            now[0] += timedelta(hours=hours)
            assert not fetcher.fetch_now()
            engine.run_once()
        assert sorted(folder.iterdir()) == [good]        # the last good cycle kept
        assert webhook_server.alerts() == []             # 72 h old, not older: still planned on
        now[0] += timedelta(minutes=30)
        engine.run_once()
        engine.alerts.wait_for_deliveries(WAIT_S)
        [raised] = webhook_server.alerts()
        assert (raised["kind"], raised["state"], raised["time"]) == ("engine", "raised", "2025-02-09T00:30:00Z")
        text = raised["text"]
        assert text.startswith("unit_1033: forecast ") and "ocean-20250206T0000Z.nc" in text
        assert "was issued 2025-02-06 00:00:00Z, 3 days ago, more than max_forecast_age_h 72" in text
        assert "fetching it has failed since 2025-02-08 12:00Z: " in text and "127.0.0.1" in text
        assert fetch_log(caplog) == ["WARNING"]          # three failures, logged once

        with opendap_server({"cmems": served(shared_data / CMEMS, shift_h=72)}, port=port):
            now[0] += timedelta(minutes=30)
            assert fetcher.fetch_now()                   # the server is back with the next cycle
        engine.run_once()
        engine.alerts.wait_for_deliveries(WAIT_S)
    finally:
        fetcher.stop()
        engine.close()
    assert fetch_log(caplog) == ["WARNING", "INFO"]     # and once when it works again
    raised, cleared = webhook_server.alerts()
    assert (cleared["kind"], cleared["state"], cleared["time"]) == ("engine", "cleared", "2025-02-09T01:00:00Z")
    assert cleared["text"].startswith("unit_1033: planning on a forecast again: ")
    assert "ocean-20250209T0000Z.nc" in cleared["text"] and cleared["text"].endswith("issued 2025-02-09 00:00Z")
