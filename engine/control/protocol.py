"""The control socket's wire format: newline-delimited JSON objects, each carrying the protocol version.

A conversation (server lines `<`, client lines `>`):

    < {"v": 1, "type": "hello", "protocol": 1, "engine_pid": 4242, "gliders": ["usf-sam"]}
    > {"v": 1, "type": "hello", "client": "genios-tui", "after": 1187}
    < {"v": 1, "type": "snapshot", "snapshot": {...}}          (again whenever it changes)
    < {"v": 1, "type": "event", "event": {"id": 1188, "kind": "surfacing", ...}}
    > {"v": 1, "type": "command", "id": "c7", "name": "mode", "glider": "usf-sam", "args": {"mode": "manual"}}
    < {"v": 1, "type": "ack", "id": "c7", "text": "usf-sam: mode autonomous -> manual"}
    < {"v": 1, "type": "reject", "id": "c8", "reason": "usf-sam: no plan to approve"}

`after` (optional) is the id of the last event the client saw: the server sends the
events after it first (a reconnecting client misses nothing). A line that is not a
JSON object, names another protocol version, or is not a message this version knows
is answered with a `reject` saying why (with the command's id when it had one); a
client that said hello with another version is told so and disconnected. Nothing a
client sends can stop the server: a line is at most MAX_LINE_BYTES, its JSON nested
at most MAX_JSON_DEPTH deep, and every field of a client message is checked for its
type and size (`parse_client_line` gives the message or the reason, never raises).
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

PROTOCOL_VERSION = 1
SOCKET_NAME = "engine.sock"
MAX_LINE_BYTES = 64 * 1024      # a command is a few hundred bytes; a longer line is refused, not buffered
MAX_JSON_DEPTH = 32             # a message nests 3 deep, a snapshot 7; 60 KB of '[' took json into RecursionError
COMMAND_NAMES = ("mode", "approve", "poll", "stop")
# The arguments each command takes (`by`: what the client calls its user, kept only as a note).
COMMAND_ARGS = {"mode": ("mode", "reason", "by"), "approve": ("plan_id", "by"), "poll": ("by",), "stop": ("by",)}
MAX_TEXT = {"mode": 20, "reason": 500, "by": 80, "client": 80, "glider": 100}
CLIENT_TYPES = ("hello", "command", "snapshot")
# sun_path holds 108 bytes on Linux, the terminating NUL included.
MAX_SOCKET_PATH_BYTES = 107


@dataclass(frozen=True)
class Answer:
    """The engine's answer to a command: accepted (ok) or refused, with the one-line reason."""

    ok: bool
    text: str
    details: dict = field(default_factory=dict)     # e.g. {"plan_id": 7}: what a client acts on next



class ProtocolError(Exception):
    """A line that is not a message of this protocol: str() is the reason, `id` the command's id if it had one."""

    def __init__(self, reason: str, message_id: str | None = None):
        super().__init__(reason)
        self.id = message_id


def socket_path(state_dir: Path | str) -> Path:
    return Path(state_dir) / SOCKET_NAME


def encode(kind: str, **fields) -> bytes:
    """One message as its line (with the newline)."""
    return (json.dumps({"v": PROTOCOL_VERSION, "type": kind, **fields}, separators=(",", ":"), default=str)
            + "\n").encode("utf-8")


def decode(line: bytes) -> dict:
    """A line from the other side as a message; ProtocolError (with the reason) if it is not one.

    Checks only the envelope (a JSON object of this version with a type); what the
    fields of each type must hold is checked by `check_client_message`.
    """
    if len(line) > MAX_LINE_BYTES:
        raise ProtocolError(f"line too long ({len(line)} bytes, at most {MAX_LINE_BYTES})")
    try:
        message = json.loads(line.decode("utf-8"))
    except UnicodeDecodeError:
        raise ProtocolError("not UTF-8 text") from None
    except RecursionError:
        raise ProtocolError(f"JSON nested deeper than {MAX_JSON_DEPTH}") from None
    except ValueError as exc:
        raise ProtocolError(f"not JSON ({' '.join(str(exc).split())[:200]})") from None
    if _depth(message) > MAX_JSON_DEPTH:
        raise ProtocolError(f"JSON nested deeper than {MAX_JSON_DEPTH}")
    if not isinstance(message, dict):
        raise ProtocolError(f"not a JSON object (a {type(message).__name__})")
    message_id = message.get("id") if isinstance(message.get("id"), str) and len(message["id"]) <= 64 else None
    version = message.get("v")
    if version != PROTOCOL_VERSION or isinstance(version, bool):
        raise ProtocolError(f"protocol version {_show(version)} is not spoken here (this engine speaks "
                            f"{PROTOCOL_VERSION})", message_id)
    if not isinstance(message.get("type"), str):
        raise ProtocolError("no message type", message_id)
    return message


def _depth(value) -> int:
    """How deep lists and objects nest in a decoded value (iteratively: no recursion to exhaust)."""
    deepest, stack = 0, [(value, 1)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, (dict, list)):
            deepest = max(deepest, depth)
            if deepest > MAX_JSON_DEPTH:
                return deepest
            stack.extend((v, depth + 1) for v in (item.values() if isinstance(item, dict) else item))
    return deepest


def _text(value, field: str, what: str, message_id: str | None = None) -> None:
    """ProtocolError unless `value` (when given) is a string of at most MAX_TEXT[field] characters."""
    if value is not None and (not isinstance(value, str) or len(value) > MAX_TEXT[field]):
        raise ProtocolError(f"{what}: {field} must be a string of at most {MAX_TEXT[field]} characters, got "
                            f"{_show(value)}", message_id)


def _show(value) -> str:
    """A value a client sent, as a reason shows it: short, on one line."""
    text = " ".join(repr(value).split())
    return text if len(text) <= 60 else text[:57] + "..."


def check_client_message(message: dict) -> None:
    """ProtocolError unless `message` is a client message this version knows, with sound fields."""
    kind, message_id = message["type"], message.get("id")
    if kind not in CLIENT_TYPES:
        raise ProtocolError(f"unknown message type {_show(kind)} (a client sends one of {', '.join(CLIENT_TYPES)})",
                            message_id if isinstance(message_id, str) and len(message_id) <= 64 else None)
    if kind == "hello":
        after = message.get("after")
        if after is not None and (isinstance(after, bool) or not isinstance(after, int) or not 0 <= after < 2 ** 63):
            raise ProtocolError(f"hello: after must be the id of an event (a whole number >= 0), got {_show(after)}")
        _text(message.get("client"), "client", "hello")
    if kind == "command":
        if not isinstance(message_id, str) or not message_id or len(message_id) > 64:
            raise ProtocolError("command without an id (a string of 1 to 64 characters)")
        name = message.get("name")
        if name not in COMMAND_NAMES:
            raise ProtocolError(f"unknown command {_show(name)} (one of {', '.join(COMMAND_NAMES)})", message_id)
        glider = message.get("glider")
        if glider is not None and (not isinstance(glider, str) or len(glider) > MAX_TEXT["glider"]):
            raise ProtocolError(f"{name}: glider must be a name, got {_show(glider)}", message_id)
        args = message.get("args", {})
        if args is None:
            args = {}
        if not isinstance(args, dict):
            raise ProtocolError(f"{name}: args must be an object, got {_show(args)}", message_id)
        unknown = [k for k in args if k not in COMMAND_ARGS[name]]
        if unknown:
            raise ProtocolError(f"{name}: unknown argument {_show(unknown[0])} ({name} takes "
                                f"{', '.join(COMMAND_ARGS[name])})", message_id)
        for field in ("reason", "by"):
            _text(args.get(field), field, name, message_id)
        if name == "mode" and (not isinstance(args.get("mode"), str) or len(args["mode"]) > MAX_TEXT["mode"]):
            raise ProtocolError("mode: args.mode must be manual, autonomous or dry_run", message_id)
        if name == "approve":
            plan_id = args.get("plan_id")
            if plan_id is not None and (isinstance(plan_id, bool) or not isinstance(plan_id, int)
                                        or not 1 <= plan_id < 2 ** 63):
                raise ProtocolError(f"approve: args.plan_id must be a plan number, got {_show(plan_id)}", message_id)


def parse_client_line(line: bytes) -> dict | ProtocolError:
    """A client's line as the message it is, or the ProtocolError saying why not (never raises)."""
    try:
        message = decode(line)
        check_client_message(message)
    except ProtocolError as exc:
        return exc
    return message


class LineReader:
    """Splits a byte stream into lines; a line longer than MAX_LINE_BYTES is cut off and reported."""

    def __init__(self):
        self._buffer = bytearray()
        self._discarding = False

    def feed(self, data: bytes) -> list[bytes | ProtocolError]:
        out: list[bytes | ProtocolError] = []
        self._buffer += data
        while True:
            end = self._buffer.find(b"\n")
            if end < 0:
                if len(self._buffer) > MAX_LINE_BYTES:
                    if not self._discarding:
                        out.append(ProtocolError(f"line too long (over {MAX_LINE_BYTES} bytes)"))
                    self._discarding = True
                    self._buffer.clear()
                return out
            line = bytes(self._buffer[:end])
            del self._buffer[:end + 1]
            if self._discarding:    # the tail of a line already refused
                self._discarding = False
                continue
            if line.strip():
                out.append(line)
