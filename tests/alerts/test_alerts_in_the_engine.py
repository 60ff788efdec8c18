"""The engine's own alerts: a dead channel holds up no cycle, nothing raised is lost across a restart,
and the engine calls when it cannot do its job (a dockserver down too long, plans refused in a row)."""
from __future__ import annotations

import queue
import shutil
import threading
from datetime import datetime, timedelta, timezone

import yaml

from engine.config import load_config
from engine.run.loop import Engine
from tests.alerts.conftest import WAIT_S, wait_until

LOW_BATTERY = [{"sensor": "m_battery", "label": "battery", "min": 16.0}]   # unit_1033 reports about 15.05 V


def with_alerts(site, channels, mode="autonomous", safety=None, **alerts):
    overrides = {} if safety is None else {"safety": safety}
    site.write_config(mode=mode, **overrides)
    data = yaml.safe_load(site.config.read_text())
    data["alerts"] = {"channels": channels, **alerts}
    site.config.write_text(yaml.safe_dump(data, sort_keys=False))
    return load_config(site.config)


def next_event(events: queue.Queue, what: str, seen: set):
    while True:
        event = events.get(timeout=WAIT_S)
        if event.what == what and event.plan_id not in seen:
            seen.add(event.plan_id)
            return event


def deliveries(engine, channel: str) -> list[tuple[str, int]]:
    return [(d["state"], d["attempts"]) for a in engine.journal.alerts() for d in a["deliveries"]
            if d["channel"] == channel]


def test_a_dead_mail_server_never_holds_up_a_cycle(site, real_logs, webhook_server, black_hole):
    dead = {"type": "email", "name": "dead mail", "host": "127.0.0.1", "port": black_hole.port, "security": "none",
            "to": ["p@example.org"], "from_address": "g@example.org", "timeout_s": 120}
    config = with_alerts(site, [dead, webhook_server.channel()], health={"limits": LOW_BATTERY})
    engine = Engine(config).open()
    events: queue.Queue = queue.Queue()
    engine.add_sink(events.put)
    stop = threading.Event()
    thread = threading.Thread(target=engine.run, args=(stop,), daemon=True)
    thread.start()
    uploads: set = set()
    try:
        site.drop_log(real_logs[0])
        next_event(events, "plan verified", uploads)
        wait_until(lambda: len(webhook_server.posts) == 1, what="the battery alert through the webhook")
        wait_until(lambda: black_hole.holding == 1, what="the mail server taking the connection")
        # The mail server has said nothing since; meanwhile the glider surfaces again and is flown,
        # and the engine answers a pilot's command at once.
        site.drop_log(real_logs[1])
        second = next_event(events, "plan verified", uploads)
        assert engine.submit("mode", "unit_1033", mode="manual", by="test").result(WAIT_S).ok
        assert second.plan_id == 2 and black_hole.holding == 1
        assert deliveries(engine, "dead mail") == [("pending", 0)]
        assert webhook_server.alerts()[0]["kind"] == "health" and len(webhook_server.posts) == 1
    finally:
        black_hole.close()
        stop.set()
        thread.join(WAIT_S)
        engine.close()
    assert not thread.is_alive()


def test_an_alert_raised_before_a_stop_is_delivered_by_the_next_engine_once(site, real_logs, webhook_server):
    config = with_alerts(site, [webhook_server.channel()], health={"limits": LOW_BATTERY}, retry_first_s=600)
    site.drop_log(real_logs[0])
    webhook_server.fail_next(100)                         # the chat is down tonight
    engine = Engine(config).open()
    try:
        engine.run_once()
        engine.alerts.wait_for_deliveries(WAIT_S, first_attempts_only=True)
        assert deliveries(engine, "team chat") == [("pending", 1)]            # the first attempt failed
    finally:
        engine.close()                                    # the retry (in 10 min) never comes from this engine
    assert webhook_server.posts == [] and webhook_server.refused == 1
    webhook_server.fail_next(0)
    engine = Engine(load_config(site.config)).open()      # the chat is back, and so is the engine
    try:
        assert engine.alerts.wait_for_deliveries(WAIT_S)
        engine.run_once()                                 # the battery is still low: still the same alert
        assert engine.alerts.wait_for_deliveries(WAIT_S)
        assert deliveries(engine, "team chat") == [("delivered", 2)]
    finally:
        engine.close()
    [post] = webhook_server.alerts()
    assert (post["kind"], post["state"]) == ("health", "raised")


def test_the_engine_calls_when_a_dockserver_is_down_too_long_and_when_it_is_back(site, webhook_server):
    config = with_alerts(site, [webhook_server.channel()], engine={"degraded_min": 15})
    now = [datetime(2026, 5, 1, 0, 0, tzinfo=timezone.utc)]
    engine = Engine(config, clock=lambda: now[0]).open()
    aside = site.root / "ds-moved"
    try:
        shutil.move(site.ds, aside)                       # the dockserver's folder is gone (an unmounted share)
        for _ in range(16):
            engine.run_once()
            now[0] += timedelta(minutes=1)
        engine.alerts.wait_for_deliveries(WAIT_S)
        [raised] = webhook_server.alerts()
        assert (raised["kind"], raised["state"], raised["time"]) == ("engine", "raised", "2026-05-01T00:15:00Z")
        assert raised["text"].startswith("unit_1033: the engine cannot do its job: the dockserver has been failing "
                                         "for 15 min (16 cycles): ")
        shutil.move(aside, site.ds)
        engine.run_once()
        engine.alerts.wait_for_deliveries(WAIT_S)
    finally:
        engine.close()
    cleared = webhook_server.alerts()[1]
    assert (cleared["state"], cleared["time"]) == ("cleared", "2026-05-01T00:16:00Z")
    assert cleared["text"] == "unit_1033: the dockserver works again (it had failed since 2026-05-01 00:00Z, 16 min)"
    assert len(webhook_server.posts) == 2


def test_plans_refused_in_a_row_call_a_pilot(site, real_logs, webhook_server):
    safety = {"max_first_waypoint_km": 0.2, "max_leg_km": 30}      # no plan toward a target 27 km off can pass
    config = with_alerts(site, [webhook_server.channel()], safety=safety, engine={"refused_in_a_row": 2})
    # the second fix misses its prediction by 1.1 km where the glider's own current predicts 0.7 km: the
    # engine would distrust the forecast and steer as naive, whose plan fits the rules; kept on the forecast
    data = yaml.safe_load(site.config.read_text())
    data["gliders"][0]["forecast_trust"] = {"switch": False}
    site.config.write_text(yaml.safe_dump(data, sort_keys=False))
    config = load_config(site.config)
    engine = Engine(config).open()
    try:
        site.drop_log(real_logs[0])
        engine.run_once()
        assert engine.journal.plans("unit_1033")[0].state == "refused"
        site.drop_log(real_logs[1])
        engine.run_once()
        engine.alerts.wait_for_deliveries(WAIT_S)
    finally:
        engine.close()
    [raised] = webhook_server.alerts()
    assert raised["kind"] == "engine" and raised["text"].startswith(
        "unit_1033: the last 2 plans were refused by the safety check, so nothing new goes to the glider; the "
        "newest: refused by the safety check: ")


def test_a_restarted_engine_never_calls_overdue_before_its_first_cycle_caught_up(site, real_logs, webhook_server):
    config = with_alerts(site, [webhook_server.channel()])
    site.drop_log(real_logs[0])                                # fix 07:20:59 (log time), recorded by a first engine
    first_fix = datetime(2025, 1, 26, 7, 20, 59, tzinfo=timezone.utc) + site.shift
    engine = Engine(config, clock=lambda: first_fix + timedelta(minutes=5)).open()
    engine.run_once()
    engine.close()
    site.drop_log(real_logs[1])                                # the glider surfaced again (11:57) while it was down
    later = first_fix + timedelta(hours=6)                     # past the first fix's overdue time (5 h 12 min)
    engine = Engine(load_config(site.config), clock=lambda: later).open()
    try:
        assert engine.alerts.check() == []                     # the journal has not caught up yet: no false alarm
        engine.run_once()                                      # ... and once it has, the glider is not overdue
        assert engine.alerts.check() == [] and len(engine.journal.surfacings("unit_1033")) == 2
    finally:
        engine.close()
    assert webhook_server.posts == []
