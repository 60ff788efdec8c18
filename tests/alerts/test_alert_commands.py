"""`genios alerts test`, `genios alerts list` and `genios engine watchdog`, with real receivers and real engine processes."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest
import yaml

from engine.cli import main
from engine.config import load_config
from engine.journal.heartbeat import heartbeat_path, read_heartbeat
from engine.journal.store import Journal
from engine.run.loop import Engine
from tests.alerts.conftest import WAIT_S, free_port, wait_until
from tests.engine_process import engine_process


def with_alerts(site, channels, **alerts):
    site.write_config(mode="autonomous")
    data = yaml.safe_load(site.config.read_text())
    data["alerts"] = {"channels": channels, "retry_first_s": 0.2, **alerts}
    site.config.write_text(yaml.safe_dump(data, sort_keys=False))
    return site.config


def test_alerts_test_reports_each_channel_and_journals_it(site, smtp_server, webhook_server, tmp_path, capsys):
    paged = tmp_path / "paged.json"
    dead_port = free_port()
    config = with_alerts(site, [
        smtp_server.channel(),
        webhook_server.channel(),
        {"type": "webhook", "name": "old chat", "url": f"http://127.0.0.1:{dead_port}/hook", "timeout_s": 5},
        {"type": "command", "name": "pager", "run": [sys.executable, "-c",
                                                     f"import sys; open({str(paged)!r}, 'w').write(sys.stdin.read())"]},
    ])
    Engine(load_config(config)).open().close()              # an engine has run here: there is a journal
    assert main(["alerts", "test", "--config", str(config)]) == 1
    out = capsys.readouterr().out.splitlines()
    assert out == [
        f"night pilot mail (e-mail to pilot@example.org via 127.0.0.1:{smtp_server.port} (STARTTLS)): delivered: "
        f"accepted by 127.0.0.1:{smtp_server.port}",
        f"team chat (webhook POST to {webhook_server.url}): delivered: HTTP 200 from "
        f"127.0.0.1:{webhook_server.httpd.server_address[1]}",
        f"old chat (webhook POST to http://127.0.0.1:{dead_port}/hook): FAILED: 127.0.0.1:{dead_port}: connection "
        "refused",
        f"pager (command {sys.executable} -c import sys; open({str(paged)!r}, 'w').write(sys.stdin.read())): "
        f"delivered: {sys.executable} exited 0",
    ]
    [mail] = smtp_server.alerts()
    [post] = webhook_server.alerts()
    assert mail == post == json.loads(paged.read_text())
    assert post["kind"] == "test" and post["state"] == "raised" and post["glider"] == "unit_1033"
    assert "if you read this, this channel reaches you" in post["text"]

    assert main(["alerts", "list", "--config", str(config)]) == 0
    listed = capsys.readouterr().out.splitlines()
    assert listed[0] == f"#{post['id']} {post['time']} unit_1033 test raised: {post['text']}"
    assert listed[1].startswith("    night pilot mail: delivered (1 attempt, ")
    assert listed[3] == f"    old chat: FAILED after 1 attempt: 127.0.0.1:{dead_port}: connection refused"
    assert main(["alerts", "list", "--open", "--config", str(config)]) == 0   # a test is never an open trouble
    assert capsys.readouterr().out == "no alerts open\n"

    assert main(["alerts", "test", "--channel", "team chat", "--json", "--config", str(config)]) == 0
    report = json.loads(capsys.readouterr().out)
    assert [(c["name"], c["type"], c["delivered"]) for c in report["channels"]] == [("team chat", "webhook", True)]
    assert len(webhook_server.posts) == 2 and len(smtp_server.mails) == 1


def test_alerts_test_without_channels_or_with_an_unknown_one_is_one_line(site, capsys):
    site.write_config()
    assert main(["alerts", "test", "--config", str(site.config)]) == 2
    assert capsys.readouterr().err == (f"genios alerts: {site.config}: no alert channels configured (alerts.channels; "
                                       "see config/README.md)\n")
    with_alerts(site, [{"type": "command", "run": ["true"]}])
    assert main(["alerts", "test", "--channel", "chat", "--config", str(site.config)]) == 2
    assert "no alert channel named 'chat' (configured: command true)" in capsys.readouterr().err


def test_a_health_alert_from_a_real_log_is_listed_with_its_deliveries(site, real_logs, webhook_server, capsys):
    limits = [{"sensor": "m_battery", "label": "battery", "min": 16.0}]   # unit_1033 reports about 15.05 V
    config = with_alerts(site, [webhook_server.channel()], health={"limits": limits})
    site.drop_log(real_logs[0])
    engine = Engine(load_config(config)).open()
    try:
        engine.run_once()
        assert engine.alerts.wait_for_deliveries(WAIT_S)
    finally:
        engine.close()
    [post] = webhook_server.alerts()
    assert post["kind"] == "health" and post["state"] == "raised"
    # the last dialog of the first log: sensor:m_battery(volts)=15.0313540466493
    assert post["text"].startswith("unit_1033: battery m_battery = 15.03 volts, below its limit 16 (surfacing at ")
    assert main(["alerts", "list", "--open", "--json", "--config", str(config)]) == 0
    [listed] = json.loads(capsys.readouterr().out)["alerts"]
    assert (listed["id"], listed["key"], listed["text"]) == (post["id"], "limit:m_battery", post["text"])
    assert [(d["channel"], d["state"], d["attempts"]) for d in listed["deliveries"]] == [("team chat", "delivered", 1)]


def _watchdog(site) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "engine.cli", "engine", "watchdog", "--config", str(site.config)],
                          capture_output=True, text=True, timeout=120)


def _cycled_since(site, t: float) -> bool:
    h = read_heartbeat(heartbeat_path(site.state, site.glider)) or {}
    return bool(h) and heartbeat_path(site.state, site.glider).stat().st_mtime > t


@pytest.mark.slow
def test_the_watchdog_pages_once_when_the_engine_is_killed_and_the_engine_clears_it(site, webhook_server):
    with_alerts(site, [webhook_server.channel()])
    proc = engine_process(site.config)
    try:
        started = time.time() - 1
        wait_until(lambda: _cycled_since(site, started), what="the engine's first cycle")
        ok = _watchdog(site)
        assert ok.returncode == 0, ok.stderr
        assert ok.stdout.startswith(f"unit_1033: engine running (pid {proc.pid}), last cycle ")
        os.kill(proc.pid, signal.SIGKILL)                     # no clean stop: the kernel drops the lock
        proc.wait()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    gone = _watchdog(site)
    assert gone.returncode == 1, gone.stderr
    [raised] = webhook_server.alerts()
    assert (raised["kind"], raised["state"], raised["glider"]) == ("engine", "raised", "unit_1033")
    assert raised["text"].startswith(f"unit_1033: no GENIoS engine is running for it (pid {proc.pid}); its last "
                                     "cycle finished at ")
    assert gone.stdout.splitlines() == [f"unit_1033: {raised['text']}", "    alert raised through team chat: delivered"]
    again = _watchdog(site)                                   # the timer runs it again: nothing twice
    assert again.returncode == 1 and len(webhook_server.posts) == 1
    assert again.stdout == f"unit_1033: {raised['text']}\n"

    proc = engine_process(site.config)                                      # back: the engine itself says so
    try:
        wait_until(lambda: len(webhook_server.posts) == 2, what="the cleared message")
        cleared = webhook_server.alerts()[1]
        assert (cleared["kind"], cleared["state"]) == ("engine", "cleared")
        assert cleared["text"] == f"unit_1033: a GENIoS engine is running for it again (pid {proc.pid})"
        back = _watchdog(site)
        assert back.returncode == 0 and len(webhook_server.posts) == 2
    finally:
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=WAIT_S) == 0
    j = Journal(site.state / "journal.sqlite", readonly=True)
    try:
        rows = j.alerts("unit_1033")
    finally:
        j.close()
    assert [(r["state"], r["details"]["by"]) for r in rows] == [("raised", "watchdog"), ("cleared", "engine")]
