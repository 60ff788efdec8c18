"""A client of the engine's control socket, blocking: the CLI's commands and the TUI's reader thread.

    client = ControlClient.connect(state_dir, client="genios mode set")   # EngineNotRunning if none answers
    answer = client.command("mode", "usf-sam", mode="manual")            # Answer(ok, text)
    for message in client.messages(): ...                                # snapshots, events, acks, rejects

`send_command` may be called from another thread than the one reading (the TUI's UI
thread sends, its reader thread reads): sends are serialised by a lock.
"""
from __future__ import annotations

import itertools
import select
import socket
import threading
import time
from pathlib import Path

from engine.control import protocol as p
from engine.control.protocol import Answer

CONNECT_TIMEOUT_S = 5.0
BACKLOG_RETRY_S = 0.05  # a full backlog has no event to wait on: try again this soon


class EngineNotRunning(Exception):
    """No engine answers on the state folder's control socket (str(): why, one line)."""


class ConnectionLost(Exception):
    """The engine went away (or broke the protocol) mid-conversation."""


class ControlClient:
    def __init__(self, sock: socket.socket, hello: dict):
        self._sock = sock
        self.hello = hello
        self._reader = p.LineReader()
        self._poller = select.poll()
        self._poller.register(sock, select.POLLIN)
        self._pending: list[dict] = []
        self._send_lock = threading.Lock()
        self._ids = itertools.count(1)
        self._closed = False

    @classmethod
    def connect(cls, state_dir: Path | str, *, client: str = "genios", after: int | None = None,
                timeout_s: float = CONNECT_TIMEOUT_S) -> "ControlClient":
        """Connect and say hello (`after`: the last event id seen, to get the ones since)."""
        path = p.socket_path(state_dir)
        sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        sock.settimeout(timeout_s)
        deadline = time.monotonic() + timeout_s
        while True:
            try:
                sock.connect(str(path))
                break
            except FileNotFoundError:
                sock.close()
                raise EngineNotRunning(f"no engine is running for {state_dir} (no {path})") from None
            except BlockingIOError:
                # A Unix socket's backlog is full (a burst of clients): the engine is draining it.
                if time.monotonic() < deadline:
                    time.sleep(BACKLOG_RETRY_S)
                    continue
                sock.close()
                raise EngineNotRunning(f"no engine took the connection on {path} within {timeout_s:g} s") from None
            except OSError as exc:
                sock.close()
                raise EngineNotRunning(f"no engine answers on {path} ({exc.strerror or exc})") from None
        self = cls(sock, {})
        try:
            hello = self.read(timeout_s)
        except ConnectionLost as exc:
            self.close()
            raise EngineNotRunning(f"the engine on {path} hung up before saying hello ({exc})") from None
        if hello is not None and hello.get("type") == "reject":     # full: it says why
            self.close()
            raise EngineNotRunning(f"the engine on {path} refused the connection: {hello.get('reason')}")
        if hello is None or hello.get("type") != "hello":
            self.close()
            raise EngineNotRunning(f"the engine on {path} did not say hello")
        self.hello = hello
        self._send(p.encode("hello", client=client, after=after))
        return self

    # --- reading ---------------------------------------------------------------------------

    def read(self, timeout_s: float | None = None) -> dict | None:
        """The next message, or None when `timeout_s` passed without one; ConnectionLost when the engine went."""
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        while not self._pending:
            left = None if deadline is None else max(0.0, deadline - time.monotonic())
            try:
                # poll, not select: select cannot watch a descriptor above 1023 (a busy process has those)
                ready = self._poller.poll(None if left is None else left * 1000)
            except (OSError, ValueError) as exc:
                raise ConnectionLost(str(exc)) from None
            if not ready:
                return None
            try:
                data = self._sock.recv(65536)
            except (BlockingIOError, socket.timeout):
                continue
            except OSError as exc:
                raise ConnectionLost(exc.strerror or str(exc)) from None
            if not data:
                raise ConnectionLost("the engine closed the connection")
            for item in self._reader.feed(data):
                if isinstance(item, p.ProtocolError):
                    raise ConnectionLost(f"the engine sent a bad line: {item}")
                try:
                    self._pending.append(p.decode(item))
                except p.ProtocolError as exc:
                    raise ConnectionLost(f"the engine sent a bad line: {exc}") from None
        return self._pending.pop(0)

    def messages(self):
        """Every message until the connection is lost (then ConnectionLost)."""
        while True:
            message = self.read()
            if message is not None:
                yield message

    # --- commands ------------------------------------------------------------------------------

    def send_command(self, name: str, glider: str | None = None, **args) -> str:
        """Send a command; returns its id (its ack or reject arrives among the messages)."""
        message_id = f"c{next(self._ids)}"
        self._send(p.encode("command", id=message_id, name=name, glider=glider, args=args))
        return message_id

    def command(self, name: str, glider: str | None = None, *, timeout_s: float = 30.0, **args) -> Answer:
        """Send a command and wait for its answer (other messages meanwhile are dropped)."""
        message_id = self.send_command(name, glider, **args)
        deadline = time.monotonic() + timeout_s
        while True:
            left = deadline - time.monotonic()
            message = self.read(max(left, 0.0)) if left > 0 else None
            if message is None:
                return Answer(False, f"{name}: the engine did not answer within {timeout_s:g} s")
            if message.get("id") != message_id:
                continue
            if message["type"] == "ack":
                details = message.get("details")
                return Answer(True, str(message.get("text", "")), details if isinstance(details, dict) else {})
            if message["type"] == "reject":
                return Answer(False, str(message.get("reason", "")))

    def send_raw(self, line: bytes) -> None:
        """Send bytes as they are (tests of what the server does with nonsense)."""
        self._send(line)

    def _send(self, line: bytes) -> None:
        with self._send_lock:
            try:
                self._sock.sendall(line)
            except OSError as exc:
                raise ConnectionLost(exc.strerror or str(exc)) from None

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            try:
                self._sock.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            self._sock.close()


def engine_flying(state_dir: Path | str, glider: str, *, client: str) -> ControlClient | None:
    """A connection to the running engine that flies `glider`, or None (then the journal is the way)."""
    try:
        c = ControlClient.connect(state_dir, client=client)
    except EngineNotRunning:
        return None
    if glider not in (c.hello.get("gliders") or []):
        c.close()
        return None
    return c
