"""The control socket under abuse, against a real engine and real client sockets.

A flood of clients, a client that asks for 2,500 snapshots at once, lines of nested
brackets, a process out of file descriptors, a client that says it is someone else:
the engine keeps answering the pilot, says why it refuses in one line, never spins
or fills its log with tracebacks, and records who did what from the socket itself.
"""
from __future__ import annotations

import json
import os
import pwd
import resource
import socket
import time

import pytest

from engine.control import protocol as p
from engine.control.client import ControlClient, EngineNotRunning
from engine.control import server
from engine.control.server import MAX_IN_FLIGHT
from engine.journal.store import Journal
from tests.control.conftest import WAIT_S, connect_raw, next_of, no_tracebacks, say

ME = f"uid {os.getuid()} ({pwd.getpwuid(os.getuid()).pw_name})"


def surfacings(site) -> int:
    journal = Journal(site.state / "journal.sqlite", readonly=True)
    try:
        return len(journal.surfacings("unit_1033"))
    finally:
        journal.close()


# ---------------------------------------------------------------------------- who did it


def test_who_changed_the_mode_is_the_sockets_peer_whatever_the_client_says(site, served):
    site.write_config(mode="autonomous")
    s = served()
    c = ControlClient.connect(s.state_dir, client="impostor")
    assert c.command("mode", "unit_1033", mode="manual", by="admiral nelson").ok
    assert c.command("mode", "unit_1033", mode="autonomous").ok          # the TUI sends no name at all
    c.close()
    journal = Journal(site.state / "journal.sqlite", readonly=True)
    modes = [json.loads(d["details"]) for d in journal.decisions("unit_1033", "mode")][-2:]
    journal.close()
    assert [m["by"] for m in modes] == [f"{ME} (client says 'admiral nelson')", ME]


# ---------------------------------------------------------------------------- bad lines


@pytest.mark.parametrize("line, reason", [
    (b"[" * 60_000, "JSON nested deeper than 32"),
    (b'{"v": 1, "type": "command", "id": "c1", "name": "mode", "args": ' + b'{"a": ' * 5000 + b"1" + b"}" * 5000
     + b"}", "JSON nested deeper than 32"),
    (b'{"v": 1, "type": "command", "id": "c1", "name": "poll", "args": {"name": "x"}}', "unknown argument 'name'"),
    (b'{"v": 1, "type": "command", "id": "c1", "name": "mode", "args": {"mode": "manual", "by": ["x"]}}',
     "by must be a string"),
    (b'{"v": "' + b"9" * 60_000 + b'", "type": "hello"}', "protocol version '9999"),
])
def test_a_hostile_line_gets_one_short_reject_and_the_connection_lives(site, served, caplog, line, reason):
    site.write_config()
    s = served()
    sock, f, _ = connect_raw(s.state_dir)
    next_of(f, "snapshot")
    say(f, line)
    reject = next_of(f, "reject")
    assert reason in reject["reason"] and len(reject["reason"]) < 400
    say(f, {"v": 1, "type": "command", "id": "after", "name": "poll"})
    assert next_of(f, "ack", "after")["text"] == "polling unit_1033 now"
    sock.close()
    no_tracebacks(caplog)


# ---------------------------------------------------------------------------- bounded work per client


def test_2500_snapshot_requests_cost_a_few_snapshots_and_the_pilot_is_answered(site, served, caplog):
    site.write_config()
    s = served()
    asking = b"".join(p.encode("snapshot") for _ in range(2500))
    # One client asks and hangs up at once: the pilot who connects next is answered, not left waiting.
    sock, f, _ = connect_raw(s.state_dir)
    sock.sendall(asking)
    sock.close()
    pilot = ControlClient.connect(s.state_dir, client="genios plan approve")   # its own 5 s timeouts
    assert pilot.command("poll").ok
    pilot.close()
    # One that asks and stays gets the picture a few times, not 2,500 times.
    sock, f, _ = connect_raw(s.state_dir)
    next_of(f, "snapshot")
    sock.sendall(asking + p.encode("command", id="after", name="poll"))
    snapshots = 0
    while True:
        message = json.loads(f.readline())
        if message["type"] == "snapshot":
            snapshots += 1
        if message.get("id") == "after":
            break
    assert 1 <= snapshots <= 10, snapshots
    sock.close()
    no_tracebacks(caplog)


def test_a_burst_of_commands_waits_for_a_few_answers_the_rest_is_told_to_wait(site, served):
    site.write_config()
    s = served()
    sock, f, _ = connect_raw(s.state_dir)
    next_of(f, "snapshot")
    sock.sendall(b"".join(p.encode("command", id=f"c{i}", name="poll") for i in range(100)))
    answers = {}
    while len(answers) < 100:
        message = json.loads(f.readline())
        if message["type"] in ("ack", "reject"):
            answers[message["id"]] = message
    acks = [m for m in answers.values() if m["type"] == "ack"]
    rejects = [m for m in answers.values() if m["type"] == "reject"]
    assert MAX_IN_FLIGHT <= len(acks) < 50          # not 100 commands queued in the engine at once
    assert rejects[0]["reason"] == (f"poll: {MAX_IN_FLIGHT} commands of this connection already wait for the "
                                    "engine's answer: wait for them")
    sock.close()


# ---------------------------------------------------------------------------- too many clients


def test_a_connection_that_never_says_hello_is_let_go(site, served, monkeypatch):
    monkeypatch.setattr(server, "HELLO_WAIT_S", 0.5, raising=False)
    site.write_config()
    s = served()
    sock, f, first = connect_raw(s.state_dir, hello=False)
    assert first["type"] == "hello"
    assert next_of(f, "reject")["reason"] == "no hello within 0.5 s: closing"
    assert f.readline() == b""              # its place is free for someone who talks
    sock.close()


def test_a_thousand_clients_the_cap_is_served_the_rest_told_why_and_the_engine_flies_on(site, served, real_logs,
                                                                                          caplog):
    site.write_config(mode="manual")
    s = served()
    cap = 64            # MAX_CLIENTS: this process's descriptor limit is far above 4 x 64
    held, firsts = [], []
    try:
        for _ in range(1000):
            sock, f, first = connect_raw(s.state_dir)
            held.append((sock, f))
            firsts.append(first)
        hellos = [m for m in firsts if m["type"] == "hello"]
        refused = [m for m in firsts if m["type"] == "reject"]
        assert len(hellos) == cap and len(refused) == 1000 - cap
        assert {m["reason"] for m in refused} == {
            "the engine serves 64 clients already, the most it takes: try again later"}
        assert all(f.readline() == b"" for (_, f), m in zip(held, firsts) if m["type"] == "reject")   # closed
        with pytest.raises(EngineNotRunning, match="refused the connection: the engine serves 64 clients"):
            ControlClient.connect(s.state_dir)
        # The glider's cycle does not care: a surfacing dropped now is read and planned.
        site.drop_log(real_logs[0])
        deadline = time.monotonic() + WAIT_S
        while surfacings(site) == 0:
            assert time.monotonic() < deadline, "the surfacing was never read"
            time.sleep(0.1)
    finally:
        for sock, f in held:
            f.close()
            sock.close()
    c = ControlClient.connect(s.state_dir)          # room again
    assert c.command("poll").ok
    c.close()
    warnings = [r.getMessage() for r in caplog.records if "refusing more" in r.getMessage()]
    assert warnings == ["control socket: 64 clients connected, the most this engine serves: refusing more, each "
                        "told why"]         # once for the spell, not once per client
    no_tracebacks(caplog)


def test_out_of_file_descriptors_the_socket_neither_spins_nor_logs_tracebacks(site, served, caplog):
    site.write_config()
    s = served()
    clients = [socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) for _ in range(20)]   # made while we can
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    fillers = []
    caplog.clear()
    try:
        highest = max(int(n) for n in os.listdir("/proc/self/fd"))
        resource.setrlimit(resource.RLIMIT_NOFILE, (highest + 16, hard))
        while True:                         # every descriptor this process may have, taken
            try:
                fillers.append(os.open(os.devnull, os.O_RDONLY))
            except OSError:
                break
        for c in clients:
            c.setblocking(False)
            try:
                c.connect(str(p.socket_path(s.state_dir)))
            except BlockingIOError:
                pass
        time.sleep(3.0)                     # a spinning accept loop writes thousands of lines in this time
    finally:
        for fd in fillers:
            os.close(fd)
        resource.setrlimit(resource.RLIMIT_NOFILE, (soft, hard))
    said = [r for r in caplog.records if r.name == "genios.engine" and "control socket" in r.getMessage()]
    assert not [r for r in said if r.exc_info], said[0].getMessage()
    assert len(said) <= 5, [r.getMessage() for r in said[:5]]
    assert "out of file descriptors" in said[0].getMessage()
    # One waiting client was told why (the reserve descriptor); once descriptors are back, the rest are served.
    answers = []
    for c in clients:
        c.setblocking(True)
        c.settimeout(WAIT_S)
        answers.append(json.loads(c.makefile("rb").readline()))
        c.close()
    kinds = [m["type"] for m in answers]
    assert kinds.count("hello") >= 15
    assert all(m["reason"] == "the engine is out of file descriptors: try again later"
               for m in answers if m["type"] == "reject")
    c = ControlClient.connect(s.state_dir)
    assert c.command("poll").ok
    c.close()
