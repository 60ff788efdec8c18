"""The control socket's protocol against a real engine: versions, rejects, replays, many clients."""
from __future__ import annotations

import json
import os
import socket
import stat

import pytest
from hypothesis import given, settings, strategies as st

from engine.control import protocol as p
from engine.control.client import ControlClient, EngineNotRunning
from tests.control.conftest import WAIT_S


def raw_connection(state_dir):
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.settimeout(WAIT_S)
    s.connect(str(p.socket_path(state_dir)))
    f = s.makefile("rwb")
    hello = json.loads(f.readline())
    return s, f, hello


def say(f, obj) -> None:
    f.write((obj if isinstance(obj, bytes) else json.dumps(obj).encode()) + b"\n")
    f.flush()


def next_of(f, kind):
    while True:
        line = f.readline()
        assert line, f"the server hung up while we waited for a {kind}"
        message = json.loads(line)
        if message["type"] == kind:
            return message


def greeted(state_dir):
    """A raw connection past its hello: (socket, file), the first snapshot read."""
    sock, f, _ = raw_connection(state_dir)
    say(f, {"v": 1, "type": "hello"})
    next_of(f, "snapshot")
    return sock, f


def test_the_socket_is_the_owners_alone_and_says_hello_with_its_version(site, served):
    site.write_config()
    s = served()
    mode = os.stat(p.socket_path(s.state_dir)).st_mode
    assert stat.S_ISSOCK(mode) and stat.S_IMODE(mode) == 0o600
    sock, f, hello = raw_connection(s.state_dir)
    assert hello["type"] == "hello" and hello["protocol"] == p.PROTOCOL_VERSION == hello["v"]
    assert hello["gliders"] == ["unit_1033"] and hello["engine_pid"] == os.getpid()
    say(f, {"v": 1, "type": "hello", "client": "test"})
    snap = next_of(f, "snapshot")["snapshot"]
    assert snap["running"] is True and snap["gliders"][0]["name"] == "unit_1033"
    assert snap["gliders"][0]["mode"] == "autonomous"
    sock.close()


def test_another_version_is_told_why_and_disconnected(site, served):
    site.write_config()
    s = served()
    sock, f, _ = raw_connection(s.state_dir)
    say(f, {"v": 2, "type": "hello"})
    reject = json.loads(f.readline())
    assert reject["type"] == "reject" and "protocol version 2 is not spoken here (this engine speaks 1)" \
        in reject["reason"]
    assert f.readline() == b""     # hung up
    sock.close()
    # ...and the server serves on.
    c = ControlClient.connect(s.state_dir)
    assert c.command("poll").ok
    c.close()


@pytest.mark.parametrize("line, reason", [
    (b"not json at all", "not JSON"),
    (b"[1, 2]", "not a JSON object (a list)"),
    (b'{"type": "command", "id": "x"}', "protocol version None is not spoken here"),
    (b'{"v": 1}', "no message type"),
    (b'{"v": 1, "type": "launch"}', "unknown message type 'launch'"),
    (b'{"v": 1, "type": "command", "name": "mode"}', "command without an id"),
    (b'{"v": 1, "type": "command", "id": "c1", "name": "explode"}', "unknown command 'explode'"),
    (b'{"v": 1, "type": "command", "id": "c1", "name": "mode", "args": {}}', "args.mode must be"),
    (b'{"v": 1, "type": "command", "id": "c1", "name": "approve", "args": {"plan_id": -3}}', "plan_id must be"),
    (b'{"v": 1, "type": "command", "id": "c1", "name": "mode", "args": [1]}', "args must be an object"),
    (b"\xff\xfe", "not UTF-8"),
])
def test_malformed_lines_are_rejected_with_the_reason_and_the_connection_lives(site, served, line, reason):
    site.write_config()
    s = served()
    sock, f = greeted(s.state_dir)
    say(f, line)
    reject = next_of(f, "reject")
    assert reason in reject["reason"]
    if b'"id": "c1"' in line:
        assert reject["id"] == "c1"
    say(f, {"v": 1, "type": "command", "id": "after", "name": "poll"})
    ack = next_of(f, "ack")
    assert ack["id"] == "after" and ack["text"] == "polling unit_1033 now"
    sock.close()


def test_a_command_before_hello_and_a_line_too_long_are_refused(site, served):
    site.write_config()
    s = served()
    sock, f = greeted(s.state_dir)
    say(f, b"x" * (p.MAX_LINE_BYTES + 10))
    assert "line too long" in next_of(f, "reject")["reason"]
    sock.close()
    sock, f, _ = raw_connection(s.state_dir)
    say(f, {"v": 1, "type": "command", "id": "early", "name": "poll"})
    reject = next_of(f, "reject")
    assert reject["id"] == "early" and "before hello" in reject["reason"]
    sock.close()


def test_commands_are_answered_ack_or_reject_by_the_engine(site, served):
    site.write_config(mode="autonomous")
    s = served()
    c = ControlClient.connect(s.state_dir)
    assert c.command("mode", "unit_1033", mode="manual", by="test").text == "unit_1033: mode autonomous -> manual"
    again = c.command("mode", "unit_1033", mode="manual")
    assert again.ok and again.text == "unit_1033: already manual"
    bad = c.command("mode", "unit_1033", mode="warp")
    assert not bad.ok and bad.text == "unknown mode 'warp': one of manual, autonomous, dry_run"
    nobody = c.command("approve", "ghost")
    assert not nobody.ok and "this engine does not fly ghost" in nobody.text
    none = c.command("approve", "unit_1033")
    assert not none.ok and none.text == "unit_1033: no plan to approve"
    c.close()


def test_many_clients_each_get_every_event_and_a_returning_one_gets_what_it_missed(site, served, real_logs):
    site.write_config(mode="manual")
    s = served()
    clients = [ControlClient.connect(s.state_dir, client=f"c{i}") for i in range(5)]
    late_after = s.engine.last_event_id
    site.drop_log(real_logs[0])
    assert clients[0].command("poll").ok

    def events_until(client, what):
        seen = []
        while True:
            m = client.read(WAIT_S)
            assert m is not None, f"no {what} event"
            if m["type"] == "event":
                seen.append(m["event"])
                if m["event"]["what"] == what:
                    return seen

    held = [events_until(c, "plan held") for c in clients]
    ids = [[e["id"] for e in seen] for seen in held]
    assert all(i == ids[0] for i in ids) and ids[0] == sorted(ids[0])
    assert [e["what"] for e in held[0]][:2] == ["surfacing", "plan proposed"]
    for c in clients:
        c.close()
    # A client that was away (it saw up to late_after) is sent what it missed, in order, once.
    back = ControlClient.connect(s.state_dir, client="back", after=late_after)
    replayed = events_until(back, "plan held")
    assert [e["id"] for e in replayed] == ids[0]
    back.close()


def test_no_engine_no_socket(tmp_path):
    with pytest.raises(EngineNotRunning, match="no engine is running for"):
        ControlClient.connect(tmp_path)
    # A socket file a dead engine left behind: nobody answers.
    dead = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    dead.bind(str(p.socket_path(tmp_path)))
    dead.close()
    with pytest.raises(EngineNotRunning, match="no engine answers on"):
        ControlClient.connect(tmp_path)


@settings(max_examples=200)
@given(st.binary(max_size=300))
def test_decode_never_raises_anything_but_a_protocol_error(line):
    try:
        message = p.decode(line)
        p.check_client_message(message)
    except p.ProtocolError as exc:
        assert str(exc) and "\n" not in str(exc)


@given(st.lists(st.binary(max_size=50), max_size=20))
def test_the_line_reader_gives_back_the_lines_however_the_bytes_are_cut(chunks):
    stream = b"".join(chunks)
    reader = p.LineReader()
    got = []
    for chunk in chunks:
        got += reader.feed(chunk)
    complete = stream.rsplit(b"\n", 1)[0] if b"\n" in stream else b""
    assert got == [ln for ln in complete.split(b"\n") if ln.strip()] if b"\n" in stream else got == []
