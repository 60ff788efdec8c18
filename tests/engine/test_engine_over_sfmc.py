"""The engine flies a glider through SFMC's web API: the stand-in (tests/sfmc_server.py) in a process of its own.

The stand-in serves the site's dockserver tree, so the tests drop real dialog logs
into it and look at what reached to-glider, and count what the engine asked of the
API. Each fault of the issue ends as described: the glider degraded and told once
each way, nothing lost, nothing uploaded twice, the secret and the token nowhere.
"""
from __future__ import annotations

import logging
import time

import pytest
import yaml

from engine.config import load_config
from engine.dockserver import sfmc as sfmc_module
from engine.dockserver import sfmc_api
from engine.run.loop import Engine

PUT = "PUT upload-glider-files"


def sfmc_config(site, server, **glider_overrides):
    site.write_config(mode="autonomous", dockserver={"sfmc": {
        "url": server.url, "client_id_env": "SFMC_CLIENT_ID", "secret_env": "SFMC_SECRET", "timeout_s": 4}},
        **glider_overrides)


@pytest.fixture
def stand_in(site, make_sfmc):
    server = make_sfmc(site.ds)
    sfmc_config(site, server)
    return server


def kinds(before: dict, after: dict, glider: str) -> dict:
    return {k.split(" ", 1)[1]: after[k] - before.get(k, 0) for k in after
            if k.startswith(glider + " ") and after[k] != before.get(k, 0)}


def test_a_real_dialog_log_becomes_a_verified_goto_file_through_sfmc(site, real_logs, stand_in):
    site.drop_log(real_logs[0])
    engine = Engine(load_config(site.config)).open()
    try:
        [report] = engine.run_once()
        site.verified_upload(report)
        lease = site.ds / site.glider / "from-glider" / "genios-lease.json"
        assert b"engine_id" in lease.read_bytes()
        time.sleep(2.1)          # small files' listed times are whole seconds: vouched for a moment later
        engine.run_once()
        before = stand_in.stats()
        [idle] = engine.run_once()      # an idle poll: listings only, nothing downloaded or uploaded
        assert idle.error is None and idle.uploads == [] and idle.new_surfacings == []
        assert set(kinds(before, stand_in.stats(), site.glider)) == {"GET glider-folder-file-listing"}
    finally:
        engine.close()
    assert lease.read_bytes() == b""        # released on a clean stop (emptied: from-glider has no DELETE)


def test_a_log_that_grows_across_polls_is_read_in_pieces_and_uploaded_once(site, real_logs, stand_in):
    log = site.drop_log(real_logs[0])
    data = log.read_bytes()
    half = data.index(b"GPS Location:")
    log.write_bytes(data[:half])
    engine = Engine(load_config(site.config)).open()
    try:
        [first] = engine.run_once()
        assert first.error is None and first.uploads == []
        log.write_bytes(data)
        reports = [engine.run_once()[0] for _ in range(2)]
        assert [u.state for r in reports for u in r.uploads] == ["verified"]
        assert stand_in.count(site.glider, "PUT to-glider") == 1
    finally:
        engine.close()


def test_a_500_storm_degrades_the_glider_told_once_each_way_and_nothing_is_uploaded_twice(
        site, real_logs, stand_in, caplog):
    site.drop_log(real_logs[0])
    engine = Engine(load_config(site.config)).open()
    caplog.set_level(logging.INFO, logger="genios.engine")
    try:
        stand_in.control(faults=[{"kind": "500", "glider": site.glider, "count": -1}])
        for _ in range(4):
            [r] = engine.run_once()
            assert r.error is not None and "(500" in r.error
            sfmc_module._BACKOFFS.clear()       # the next poll would wait its backoff out
        assert engine.gliders[0].outages.current["kind"] == "dockserver"
        stand_in.control(faults=[])
        [r] = engine.run_once()
        assert r.error is None and [u.state for u in r.uploads] == ["verified"]
        [again] = engine.run_once()
        assert again.uploads == [] and stand_in.count(site.glider, "PUT to-glider") == 1
    finally:
        engine.close()
    said = [m for m in caplog.messages if "dockserver" in m]
    assert len([m for m in said if "degraded" in m]) == 1
    assert len([m for m in said if "recovered after 4 failed cycles" in m]) == 1


def test_an_upload_whose_answer_never_came_is_confirmed_from_to_glider_not_sent_again(site, real_logs, stand_in):
    site.drop_log(real_logs[0])
    stand_in.control(faults=[{"kind": "drop_after", "glider": site.glider, "match": "files/unit_1033/to-glider",
                              "count": 1}])
    engine = Engine(load_config(site.config)).open()
    try:
        [lost] = engine.run_once()      # the goto file landed; its answer did not
        assert "whether it was done is not known" in lost.error and lost.uploads == []
        assert engine.journal.plans(site.glider)[-1].state == "uploading"
        sfmc_module._BACKOFFS.clear()
        [r] = engine.run_once()
        assert r.error is None and [u.state for u in r.uploads] == ["verified"]
        assert "already in to-glider" in r.uploads[0].reason
        assert r.uploads[0].sha256 == site.goto_sha256
        assert stand_in.count(site.glider, "PUT to-glider") == 1
    finally:
        engine.close()


def test_one_gliders_429_storm_does_not_stop_another_glider_flying(site, real_logs, stand_in):
    data = yaml.safe_load(site.config.read_text())
    data["gliders"].append(dict(data["gliders"][0], name="unit_2000"))
    site.config.write_text(yaml.safe_dump(data, sort_keys=False))
    stand_in.glider("unit_2000")
    stand_in.control(faults=[{"kind": "429", "glider": "unit_2000", "count": -1, "retry_ms": 20_000}])
    site.drop_log(real_logs[0])
    engine = Engine(load_config(site.config)).open()
    try:
        reports = {r.glider: r for r in engine.run_once()}
        assert reports["unit_1033"].error is None and [u.state for u in reports["unit_1033"].uploads] == ["verified"]
        assert "429" in reports["unit_2000"].error
        asked = stand_in.stats().get("unit_2000 GET gliders", 0)
        reports = {r.glider: r for r in engine.run_once()}
        assert "429" in reports["unit_2000"].error or "waiting" in reports["unit_2000"].error
        assert stand_in.stats().get("unit_2000 GET gliders", 0) == asked      # held back, not hammering
    finally:
        engine.close()


def test_the_secret_and_the_token_reach_no_log_journal_health_file_or_error(site, real_logs, stand_in, caplog,
                                                                           monkeypatch):
    caplog.set_level(logging.DEBUG)
    site.drop_log(real_logs[0])
    engine = Engine(load_config(site.config)).open()
    errors = []
    try:
        for faults in ([], [{"kind": "500", "glider": site.glider, "count": 1}],
                       [{"kind": "drop_after", "glider": site.glider, "match": "to-glider", "count": 1}],
                       [{"kind": "empty200", "glider": site.glider, "match": "listing", "count": 1}]):
            stand_in.control(faults=faults, token_ttl_s=0.5)
            time.sleep(0.6)          # every token expires: signed in again
            [r] = engine.run_once()
            errors.append(r.error or "")
            sfmc_module._BACKOFFS.clear()
        monkeypatch.setenv("SFMC_SECRET", stand_in.secret + "-wrong")
        sfmc_api.TOKENS._tokens.clear()
        [r] = engine.run_once()
        errors.append(r.error or "")
        assert "refused the client id and secret" in r.error
    finally:
        engine.close()
    tokens = stand_in.tokens()
    assert len(tokens) >= 3
    texts = [caplog.text, "\n".join(errors), repr(load_config(site.config))]
    for f in sorted(site.state.rglob("*")):
        if f.is_file():
            texts.append(f.read_bytes().decode("latin-1"))
    everything = "\n".join(texts)
    for secret in [stand_in.secret, *tokens]:
        assert secret not in everything


@pytest.mark.slow
@pytest.mark.parametrize("fault", [
    {"kind": "500"}, {"kind": "empty200", "match": "listing"}, {"kind": "drop_before"},
    {"kind": "freeze", "delay_s": 10}, {"kind": "drip", "match": "listing", "delay_s": 0.5},
    {"kind": "shift_pages", "match": "listing"}, {"kind": "429", "retry_ms": 60_000},
    {"kind": "drop_after", "match": "to-glider"},
], ids=lambda f: f["kind"])
def test_each_fault_degrades_the_glider_then_it_flies_with_nothing_lost_or_sent_twice(
        site, real_logs, stand_in, caplog, fault):
    for i in range(25):     # more than a page of logs, so a listing is read page by page
        old = site.logs / f"unit_1033_2024{i % 12 + 1:02d}{i % 28 + 1:02d}T000000_network_net_0.log"
        old.write_bytes(b"an old connection with no fix\r\n")
    site.drop_log(real_logs[0])
    caplog.set_level(logging.INFO, logger="genios.engine")
    engine = Engine(load_config(site.config)).open()
    try:
        stand_in.control(faults=[{**fault, "glider": site.glider, "count": -1}])
        [r] = engine.run_once()
        assert r.error is not None and "\n" not in r.error and r.uploads == []
        assert engine.gliders[0].outages.current["kind"] == "dockserver"
        stand_in.control(faults=[])
        sfmc_module._BACKOFFS.clear()       # the pilot's `poll` after it came back, not the backoff's wait
        sfmc_api.RATE_LIMITS._until.clear()  # the server's wait is over
        reports = []
        for _ in range(3):
            [r] = engine.run_once()
            reports.append(r)
        assert reports[-1].error is None, [x.error for x in reports]
        assert [u.state for x in reports for u in x.uploads] == ["verified"]
        assert stand_in.count(site.glider, "PUT to-glider") == 1         # nothing uploaded twice
        assert engine.journal.plans(site.glider)[-1].sha256 == site.goto_sha256
    finally:
        engine.close()
    said = [m for m in caplog.messages if "unit_1033: dockserver" in m]
    assert len([m for m in said if "degraded" in m]) == 1 and len([m for m in said if "recovered" in m]) == 1
