"""The engine flies a glider through a real OpenSSH server: real logs in, verified goto files out.

The dockserver tree is a folder of this machine served by a real sshd on 127.0.0.1
(tests/sshd.py); the engine reaches it only through SFTP, as it would reach a
dockserver across the network. Link faults come from a TCP relay (tests/tcp_relay.py).
"""
from __future__ import annotations

import dataclasses
import queue
import threading
import time

import pytest
import yaml

from engine.config import load_config
from engine.dockserver.ssh import SshConfig
from engine.journal.store import Journal
from engine.run.loop import Engine
from engine.simulate.virtual import simulate
from tests.tests_paths import CONFIG_DIR
from tests.waiting import wait_for

TIMEOUT_S = 2.0
WAIT_S = 30.0     # an upper bound for things that happen within a poll or two; never a speed assertion


def ssh_config(site, sshd, *, port=None, **glider_overrides) -> None:
    site.write_config(mode="autonomous", dockserver={
        "path": str(site.ds), "ssh": sshd.settings(port=port or sshd.port, timeout_s=TIMEOUT_S, reconnect_max_s=1)},
        **glider_overrides)


def test_a_real_dialog_log_becomes_a_verified_goto_file_over_sftp(site, real_logs, make_sshd):
    server = make_sshd()
    ssh_config(site, server)
    site.drop_log(real_logs[0])
    engine = Engine(load_config(site.config)).open()
    try:
        [report] = engine.run_once()
        site.verified_upload(report)
        assert engine.gliders[0].dockserver.location.startswith(f"{server.user}@127.0.0.1:{server.port}:")
        [again] = engine.run_once()      # an idle poll: nothing new, nothing uploaded twice
        assert again.error is None and again.uploads == [] and again.new_surfacings == []
    finally:
        engine.close()
    assert not (site.ds / site.glider / ".genios-staging" / "lease.json").exists()   # released on a clean stop


def test_a_changed_host_key_is_refused_and_nothing_is_uploaded(site, real_logs, make_sshd):
    server = make_sshd()
    ssh_config(site, server)
    site.drop_log(real_logs[0])
    server.restart_with_new_host_key()          # reinstalled, or someone in between
    engine = Engine(load_config(site.config)).open()
    try:
        [report] = engine.run_once()
        assert "host key has CHANGED" in report.error and "refusing to connect" in report.error
        assert not site.goto.exists()
        assert not (site.ds / site.glider / ".genios-staging").exists()   # not even the engine's lease
        assert engine.journal.plans(site.glider) == []                    # the log was never read
        [outage] = engine.journal.outages(site.glider)
        assert "CHANGED" in outage["first_error"]

        server.pin_host_key()                   # the pilot checked the new fingerprint and pinned it
        time.sleep(1.0)                         # the next poll (reconnect_max_s: 1 s)
        [report] = engine.run_once()
        assert report.error is None and [u.state for u in report.uploads] == ["verified"]
        assert site.goto_sha256 == report.uploads[0].sha256
    finally:
        engine.close()


@pytest.mark.slow
def test_a_black_holed_dockserver_holds_up_only_its_own_glider(site, real_logs, make_sshd, make_relay, timings):
    """unit_1033 flies through a healthy server while `ghost`'s link swallows everything."""
    healthy, dead = make_sshd(), make_sshd()
    relay = make_relay(dead.port)
    dead.pin_host_key(relay.port)
    ssh_config(site, healthy)
    data = yaml.safe_load(site.config.read_text())
    ghost = dict(data["gliders"][0], name="ghost")
    ghost["dockserver"] = {"path": str(site.ds), "ssh": dead.settings(port=relay.port, timeout_s=TIMEOUT_S,
                                                                      reconnect_max_s=1)}
    data["gliders"].append(ghost)
    site.config.write_text(yaml.safe_dump(data, sort_keys=False))
    for sub in ("logs", "to-glider", "from-glider", "archive"):
        (site.ds / "ghost" / sub).mkdir(parents=True)
    relay.freeze()

    engine = Engine(load_config(site.config)).open()
    events: queue.Queue = queue.Queue()
    engine.add_sink(events.put)
    stop = threading.Event()
    runner = threading.Thread(target=engine.run, args=(stop,), daemon=True)
    runner.start()
    try:
        site.drop_log(real_logs[0])
        event = events.get(timeout=WAIT_S)
        while event.what != "plan verified":
            event = events.get(timeout=WAIT_S)
        assert event.glider == "unit_1033" and site.goto.exists()
        asked = time.monotonic()
        answer = engine.submit("poll").result(timeout=WAIT_S)
        assert answer.ok                            # answered while ghost's calls hang
        timings("a pilot's poll answered while another glider's link is black-holed", time.monotonic() - asked,
                "that glider's dockserver deadline (ssh.timeout_s)", TIMEOUT_S, TIMEOUT_S)
        worker = engine._workers["unit_1033"]
        cycles, waiting = worker.cycles, time.monotonic()
        assert wait_for(lambda: worker.cycles >= cycles + 2)   # it kept cycling through ghost's timeouts
        timings("two cycles of the healthy glider while the other's calls time out", time.monotonic() - waiting,
                "three of the other's deadlines", 3 * TIMEOUT_S, 3 * TIMEOUT_S)
    finally:
        stopping = time.monotonic()
        stop.set()
        runner.join(timeout=WAIT_S)
        engine.close()
        stopped_s = time.monotonic() - stopping
    assert not runner.is_alive()                # stopped, though ghost's link never answers
    timings("the engine stopped with one glider's link black-holed", stopped_s,
            "three of that link's deadlines, plus 2 s", 3 * TIMEOUT_S + 2, 3 * TIMEOUT_S + 2)
    health = (site.state / "heartbeat" / "ghost.json").read_text()
    assert "no answer within" in health


def test_a_simulated_mission_flown_through_sftp(tmp_path, make_sshd):
    """gsim writes real-format logs into the tree sshd serves; the engine sees it only through SFTP."""
    server = make_sshd()
    config = load_config(CONFIG_DIR / "sim-grays-reef-mooring.yaml")
    over_ssh = SshConfig(host="127.0.0.1", port=server.port, user=server.user, key_file=server.client_key,
                         known_hosts=server.known_hosts, timeout_s=5.0, reconnect_max_s=1.0)
    config = dataclasses.replace(config, gliders=tuple(
        dataclasses.replace(g, dockserver=dataclasses.replace(g.dockserver, ssh=over_ssh)) for g in config.gliders))
    [run] = simulate(config, 24.0, tmp_path)
    assert len(run.surfacings) >= 5
    assert len(run.uploads) >= 4           # a plan for (nearly) every surfacing, each verified over SFTP
    predicted = [s for s in run.surfacings if s["prediction_error_m"] is not None]
    assert predicted and max(s["prediction_error_m"] for s in predicted) < 2000
    journal = Journal(tmp_path / "state" / "journal.sqlite", readonly=True)
    try:
        uploading = [d["reason"] for d in journal.decisions(run.name, "plan uploading")]
    finally:
        journal.close()
    assert uploading and all(f"to {server.user}@127.0.0.1:{server.port}:" in r for r in uploading)


def test_closing_the_engine_on_a_dead_link_takes_one_deadline_at_most(site, real_logs, make_sshd, make_relay,
                                                                      timings):
    server = make_sshd()
    relay = make_relay(server.port)
    server.pin_host_key(relay.port)
    ssh_config(site, server, port=relay.port)
    site.drop_log(real_logs[0])
    engine = Engine(load_config(site.config)).open()
    [report] = engine.run_once()
    assert report.error is None and site.goto.exists()
    relay.freeze()                 # the lease is released on close: that call meets the black hole
    started = time.monotonic()
    closing = threading.Thread(target=engine.close, daemon=True)
    closing.start()
    closing.join(WAIT_S)
    assert not closing.is_alive()  # closed: the black-holed call gave up at its deadline
    timings("closing the engine on a black-holed link", time.monotonic() - started,
            "the link's deadline (ssh.timeout_s) plus 1 s", TIMEOUT_S + 1.0, TIMEOUT_S + 1.0)
