"""Property tests of the control protocol: whatever a client sends, a message or one short reject.

Arbitrary bytes cut anywhere, arbitrary JSON in every field of every message type,
brackets nested tens of thousands deep, lines longer than the limit: the reader and
the decoder the server uses never raise, and what they refuse comes back as a reason
that fits on one line. The last test sends such lines to a real engine's socket.
"""
from __future__ import annotations

import json

from hypothesis import HealthCheck, Phase, assume, given, settings, strategies as st

from engine.control import protocol as p
from tests.control.conftest import connect_raw, next_of, no_tracebacks

MAX_REASON = 400        # a reject is read by a pilot: one short line

json_values = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=80),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=10), inner, max_size=4),
    max_leaves=12,
)
arg_names = st.sampled_from(["mode", "reason", "by", "plan_id", "name", "glider", "after"]) | st.text(max_size=10)
messages = st.fixed_dictionaries({}, optional={
    "v": st.just(1) | json_values,
    "type": st.sampled_from(["hello", "command", "snapshot", "ack", "event"]) | json_values,
    "id": st.text(max_size=80) | json_values,
    "name": st.sampled_from(p.COMMAND_NAMES) | json_values,
    "glider": st.text(max_size=120) | json_values,
    "args": st.dictionaries(arg_names, json_values | st.text(max_size=600), max_size=4) | json_values,
    "after": st.integers() | json_values,
    "client": st.text(max_size=120) | json_values,
})


def outcome(line: bytes) -> dict | p.ProtocolError:
    """What the server makes of one line: the message, or the reason it is refused (decode, then check)."""
    try:
        message = p.decode(line)
        p.check_client_message(message)
    except p.ProtocolError as exc:
        return exc
    return message


def assert_sound(got) -> None:
    if isinstance(got, p.ProtocolError):
        reason = str(got)
        assert reason and "\n" not in reason and len(reason) <= MAX_REASON, reason[:200]
        assert got.id is None or (isinstance(got.id, str) and len(got.id) <= 64)
        assert p.encode("reject", id=got.id, reason=reason).count(b"\n") == 1
        return
    assert isinstance(got, dict) and got["type"] in p.CLIENT_TYPES
    if got["type"] == "command":
        args = got.get("args") or {}
        assert set(args) <= set(p.COMMAND_ARGS[got["name"]])      # nothing the engine's submit() could trip on
        assert all(isinstance(args.get(k), (str, type(None))) for k in ("by", "reason"))


@settings(max_examples=300, deadline=None)
@given(messages)
def test_any_message_shape_is_accepted_sound_or_refused_in_one_line(message):
    line = json.dumps(message).encode()
    got = outcome(line)
    assert_sound(got)
    assert type(got) is type(p.parse_client_line(line))


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 70_000), st.sampled_from([("[", "]"), ('{"a":', "}"), ('{"args":[', "]}")]),
       st.booleans())
def test_deep_nesting_is_refused_however_deep(depth, brackets, in_a_message):
    opening, closing = brackets
    nested = opening * depth + "1" + closing * depth
    if in_a_message:
        nested = '{"v": 1, "type": "command", "id": "c1", "name": "mode", "args": {"mode": ' + nested + "}}"
    got = outcome(nested.encode())
    assert_sound(got)
    if depth > p.MAX_JSON_DEPTH:
        assert isinstance(got, p.ProtocolError)
        assert "nested deeper than" in str(got) or "line too long" in str(got)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.binary(max_size=3000) | st.sampled_from([b"\n", b"{", b"[" * 2000, b"\xff"]), max_size=30))
def test_arbitrary_bytes_cut_anywhere_never_raise(chunks):
    reader = p.LineReader()
    for chunk in chunks:
        for item in reader.feed(chunk):
            assert_sound(item if isinstance(item, p.ProtocolError) else outcome(item))


@settings(max_examples=50, deadline=None)
@given(st.integers(p.MAX_LINE_BYTES - 5, p.MAX_LINE_BYTES * 3), st.integers(1, 70_000))
def test_a_line_over_the_limit_is_one_reject_however_it_arrives(size, cut):
    reader = p.LineReader()
    line = b"[" * size + b"\n"
    items = reader.feed(line[:cut]) + reader.feed(line[cut:]) + reader.feed(b'{"v": 1, "type": "snapshot"}\n')
    verdicts = [i if isinstance(i, p.ProtocolError) else outcome(i) for i in items]
    refused = [v for v in verdicts if isinstance(v, p.ProtocolError)]
    assert len(refused) == 1 and len(str(refused[0])) <= MAX_REASON
    assert outcome(items[-1]) == {"v": 1, "type": "snapshot"}           # the next line is read as it was sent


# What each command may carry, as the protocol promises it (the test's own word, not the code's).
ARGUMENTS = {"mode": {"mode", "reason", "by"}, "approve": {"plan_id", "by"}, "poll": {"by"}, "stop": {"by"}}


def refused(line: bytes) -> bool:
    """Must the engine refuse this line? (Anything the decoder chokes on, or arguments no command takes.)"""
    try:
        got = outcome(line)
    except Exception:  # noqa: BLE001 - a decoder that raises: the server must still refuse the line
        return True
    if isinstance(got, p.ProtocolError):
        return True
    args = got.get("args") if got["type"] == "command" else None
    return isinstance(args, dict) and not set(args) <= ARGUMENTS[got["name"]]


nested = st.builds(lambda depth, b: b[0] * depth + "1" + b[1] * depth, st.integers(p.MAX_JSON_DEPTH + 1, 20_000),
                   st.sampled_from([("[", "]"), ('{"a":', "}")]))
hostile_commands = st.builds(
    lambda name, args: {"v": 1, "type": "command", "id": "c1", "name": name, "args": args},
    st.sampled_from(["poll", "mode", "approve"]),
    st.dictionaries(st.sampled_from(["name", "glider", "by", "reason", "plan_id", "mode"]),
                    json_values, min_size=1, max_size=3))


def test_a_real_engine_answers_each_bad_line_with_one_reject_and_serves_on(site, served, caplog):
    site.write_config()
    s = served()
    as_line = lambda m: json.dumps(m).encode()   # noqa: E731
    lines = st.one_of(messages.map(as_line), hostile_commands.map(as_line), nested.map(str.encode),
                      st.binary(min_size=1, max_size=500))

    # No shrinking: each failure here costs a socket timeout.
    @settings(max_examples=60, deadline=None, phases=(Phase.explicit, Phase.reuse, Phase.generate),
              suppress_health_check=[HealthCheck.filter_too_much])
    @given(lines)
    def one_bad_line(line):
        assume(b"\n" not in line and line.strip() and refused(line))
        sock, f, _ = connect_raw(s.state_dir)
        next_of(f, "snapshot")
        f.write(line + b"\n" + p.encode("command", id="marker", name="poll"))
        f.flush()
        answers = []
        while True:
            message = json.loads(f.readline())
            if message["type"] in ("ack", "reject"):
                answers.append(message)
                if message.get("id") == "marker":
                    break
        sock.close()
        assert [a["type"] for a in answers] == ["reject", "ack"]
        assert len(answers[0]["reason"]) <= MAX_REASON and "\n" not in answers[0]["reason"]

    one_bad_line()
    no_tracebacks(caplog)
