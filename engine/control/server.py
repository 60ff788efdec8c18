"""The engine's control socket: `<state_dir>/engine.sock`, owner-only, any number of clients.

One thread serves every client with `selectors` (non-blocking sockets, a write buffer
each), so a client that stops reading holds up nobody: its buffer grows to
MAX_CLIENT_BUFFER and then it is dropped. The engine's main thread hands events over
through `on_event` (its sink) and command answers come back on the engine's Futures;
both wake the server's thread through a socket pair.

A client gets: the server's hello; after its own hello, the events after the id it
names (replayed from the journal), a snapshot, then every event and a new snapshot
whenever the picture changed (an event, a health file rewritten with news). Commands
go to the engine's queue (`Engine.submit`), whose one-line answer comes back as ack or
reject with the command's id. Nothing a client sends can raise out of this thread.
"""
from __future__ import annotations

import json
import logging
import os
import queue
import selectors
import socket
import threading
import time
from pathlib import Path

from engine import events as ev
from engine.control import protocol as p
from engine.control.snapshot import build_snapshot
from engine.errors import StartupError
from engine.journal import Journal

log = logging.getLogger("genios.engine")

SNAPSHOT_CHECK_S = 2.0              # how often the health files are looked at for news to send
MAX_CLIENT_BUFFER = 8 * 1024 * 1024  # unsent bytes a client may owe before it is dropped
MAX_REPLAY = 1000                   # events replayed to a client coming back (the snapshot has the rest)
# Fields that change on every poll without anything a pilot sees changing: not news on their own.
_VOLATILE = ("time",)
_VOLATILE_GLIDER = ("last_cycle",)


class SocketInUse(Exception):
    """Another live engine serves this state folder's socket (it flies other gliders of the folder)."""


class _Client:
    def __init__(self, sock: socket.socket, number: int):
        self.sock = sock
        self.name = f"client {number}"
        self.reader = p.LineReader()
        self.out = bytearray()
        self.said_hello = False
        self.cursor = 0                 # the id of the last event this client was sent
        self.closing = False            # close once the buffer is written


class ControlServer:
    def __init__(self, engine, *, clock_rate: float = 1.0):
        self.engine = engine
        self.config = engine.config
        self.clock_rate = clock_rate
        self.path = p.socket_path(self.config.state_dir)
        self._selector = selectors.DefaultSelector()
        self._listener: socket.socket | None = None
        self._wake_r, self._wake_w = socket.socketpair()
        self._wake_r.setblocking(False)
        self._wake_w.setblocking(False)
        self._events: queue.Queue = queue.Queue()
        self._answers: queue.Queue = queue.Queue()
        self._clients: dict[int, _Client] = {}
        self._numbers = 0
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._snapshot_key: str | None = None     # the picture last broadcast, without its volatile fields
        self._checked_at = 0.0
        self._replay_journal: Journal | None = None

    # --- life ------------------------------------------------------------------------------

    def start(self) -> "ControlServer":
        """Bind the socket (StartupError, one line, when it cannot) and serve in a thread of its own."""
        if len(os.fsencode(self.path.resolve())) > p.MAX_SOCKET_PATH_BYTES:
            raise StartupError(f"cannot start: the control socket path {self.path.resolve()} is longer than a Unix "
                               f"socket allows ({p.MAX_SOCKET_PATH_BYTES} bytes): use a shorter state_dir")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        # The engine binds here only after taking its gliders' locks, so a socket that answers is an
        # engine flying other gliders of this folder (`engine run --glider`); one that does not is a
        # dead engine's, replaced.
        if socket_answers(self.path):
            raise SocketInUse(f"the control socket {self.path} is served by another engine of this state folder: "
                              "this one runs without one (its gliders are steered through the journal)")
        try:
            self.path.unlink()
        except FileNotFoundError:
            pass
        except OSError as exc:
            raise StartupError(f"cannot start: {self.path}: {exc.strerror or exc}") from None
        listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        old = os.umask(0o177)       # owner-only from the first instant, not after a chmod
        try:
            listener.bind(str(self.path))
        except OSError as exc:
            listener.close()
            raise StartupError(f"cannot start: control socket {self.path}: {exc.strerror or exc}") from None
        finally:
            os.umask(old)
        os.chmod(self.path, 0o600)
        listener.listen(16)
        listener.setblocking(False)
        self._listener = listener
        self._selector.register(listener, selectors.EVENT_READ, "accept")
        self._selector.register(self._wake_r, selectors.EVENT_READ, "wake")
        self._thread = threading.Thread(target=self._serve, name="control-socket", daemon=True)
        self._thread.start()
        log.info("control socket %s", self.path)
        return self

    def close(self) -> None:
        self._stop.set()
        self._wake()
        if self._thread is not None:
            self._thread.join(timeout=10)
        for client in list(self._clients.values()):
            self._drop(client)
        if self._listener is not None:
            self._selector.unregister(self._listener)
            self._listener.close()
            self._listener = None
            try:
                self.path.unlink()
            except OSError:
                pass
        if self._replay_journal is not None:
            self._replay_journal.close()
            self._replay_journal = None
        self._selector.close()
        self._wake_r.close()
        self._wake_w.close()

    # --- from the engine's thread --------------------------------------------------------------

    def on_event(self, event: ev.Event) -> None:
        """The engine's sink: called from its main thread for every journal decision."""
        self._events.put(event)
        self._wake()

    def _wake(self) -> None:
        try:
            self._wake_w.send(b"x")
        except (BlockingIOError, OSError):
            pass    # already awake (the pair's buffer is full), or closing

    # --- the server's thread ----------------------------------------------------------------------

    def _serve(self) -> None:
        while not self._stop.is_set():
            try:
                ready = self._selector.select(timeout=SNAPSHOT_CHECK_S)
                for key, mask in ready:
                    if key.data == "accept":
                        self._accept()
                    elif key.data == "wake":
                        self._drain_wake()
                    else:
                        client = key.data
                        if mask & selectors.EVENT_READ:
                            self._read(client)
                        if mask & selectors.EVENT_WRITE and client.sock.fileno() >= 0:
                            self._flush(client)
                self._answer_commands()
                had_events = self._send_events()
                if had_events or time.monotonic() - self._checked_at >= SNAPSHOT_CHECK_S:
                    self._send_snapshot_if_changed(force=had_events)
            except Exception:  # noqa: BLE001 - the socket must outlive any one bad moment
                log.exception("control socket: unexpected error (serving on)")

    def _accept(self) -> None:
        try:
            sock, _ = self._listener.accept()
        except (BlockingIOError, InterruptedError):
            return
        sock.setblocking(False)
        self._numbers += 1
        client = _Client(sock, self._numbers)
        self._clients[sock.fileno()] = client
        self._selector.register(sock, selectors.EVENT_READ, client)
        names = [g.name for g in self.engine.chosen]
        self._send(client, p.encode("hello", protocol=p.PROTOCOL_VERSION, engine_pid=os.getpid(), gliders=names,
                                    clock_rate=self.clock_rate))

    def _drain_wake(self) -> None:
        try:
            while self._wake_r.recv(4096):
                pass
        except (BlockingIOError, InterruptedError):
            pass

    def _read(self, client: _Client) -> None:
        try:
            data = client.sock.recv(65536)
        except (BlockingIOError, InterruptedError):
            return
        except OSError:
            data = b""
        if not data:
            self._drop(client)
            return
        for item in client.reader.feed(data):
            if client.closing:
                return
            if isinstance(item, p.ProtocolError):
                self._reject(client, item)
                continue
            try:
                message = p.decode(item)
                p.check_client_message(message)
            except p.ProtocolError as exc:
                self._reject(client, exc)
                if not client.said_hello:   # wrong version (or nonsense) from the start: say why, hang up
                    client.closing = True
                    self._flush(client)
                continue
            self._handle(client, message)

    def _reject(self, client: _Client, exc: p.ProtocolError) -> None:
        self._send(client, p.encode("reject", id=exc.id, reason=str(exc)))

    def _handle(self, client: _Client, message: dict) -> None:
        kind = message["type"]
        if kind == "hello":
            if client.said_hello:
                self._reject(client, p.ProtocolError("hello again: one hello per connection"))
                return
            client.said_hello = True
            client.name = f"{str(message.get('client') or 'client')[:40]} ({client.name})"
            self._replay(client, message.get("after"))
            self._send(client, self._current_snapshot()[0])
            return
        if not client.said_hello:
            self._reject(client, p.ProtocolError(f"{kind} before hello: say hello first", message.get("id")))
            return
        if kind == "snapshot":
            self._send(client, self._current_snapshot()[0])
            return
        args = dict(message.get("args") or {})
        args.setdefault("by", client.name)
        future = self.engine.submit(message["name"], message.get("glider"), **args)
        future.add_done_callback(lambda f, c=client, i=message["id"]: self._answered(c, i, f))

    def _answered(self, client: _Client, message_id: str, future) -> None:
        self._answers.put((client, message_id, future))
        self._wake()

    def _answer_commands(self) -> None:
        while True:
            try:
                client, message_id, future = self._answers.get_nowait()
            except queue.Empty:
                return
            if client.sock.fileno() < 0:
                continue
            try:
                answer = future.result()
            except Exception as exc:  # noqa: BLE001
                self._send(client, p.encode("reject", id=message_id, reason=f"{type(exc).__name__}: {exc}"))
                continue
            if answer.ok:
                self._send(client, p.encode("ack", id=message_id, text=answer.text, details=answer.details))
            else:
                self._send(client, p.encode("reject", id=message_id, reason=answer.text))

    # --- events and snapshots -----------------------------------------------------------------

    def _replay(self, client: _Client, after: int | None) -> None:
        last = self.engine.last_event_id
        if after is None:
            client.cursor = last
            return
        client.cursor = after
        try:
            if self._replay_journal is None:
                self._replay_journal = Journal(self.config.journal_path, create=False, readonly=True)
            rows = self._replay_journal.decisions_since(max(after, last - MAX_REPLAY), limit=MAX_REPLAY)
        except Exception as exc:  # noqa: BLE001 - a journal that cannot be read now: the snapshot still tells the state
            log.debug("control socket: replay failed: %s", exc)
            return
        for row in rows:
            event = ev.from_decision(row)
            self._send(client, p.encode("event", event=event.to_json()))
            client.cursor = max(client.cursor, event.id)

    def _send_events(self) -> bool:
        sent = False
        while True:
            try:
                event = self._events.get_nowait()
            except queue.Empty:
                return sent
            sent = True
            line = None
            for client in list(self._clients.values()):
                if client.said_hello and event.id > client.cursor:
                    line = line or p.encode("event", event=event.to_json())
                    self._send(client, line)
                    client.cursor = event.id

    def _current_snapshot(self) -> tuple[bytes, str]:
        snapshot = build_snapshot(self.config, now=self.engine.clock(), clock_rate=self.clock_rate,
                                  engine_pid=os.getpid(), last_event_id=self.engine.last_event_id)
        return p.encode("snapshot", snapshot=snapshot), _news(snapshot)

    def _send_snapshot_if_changed(self, *, force: bool) -> None:
        """Every client gets the new picture when it differs from the last one broadcast (or after events)."""
        self._checked_at = time.monotonic()
        listeners = [c for c in self._clients.values() if c.said_hello]
        if not listeners:
            self._snapshot_key = None
            return
        line, key = self._current_snapshot()
        if force or key != self._snapshot_key:
            self._snapshot_key = key
            for client in listeners:
                self._send(client, line)

    # --- bytes out -----------------------------------------------------------------------------

    def _send(self, client: _Client, line: bytes) -> None:
        if client.sock.fileno() < 0:
            return
        client.out += line
        if len(client.out) > MAX_CLIENT_BUFFER:
            log.warning("control socket: %s stopped reading; dropping it", client.name)
            self._drop(client)
            return
        self._flush(client)

    def _flush(self, client: _Client) -> None:
        try:
            while client.out:
                sent = client.sock.send(client.out)
                del client.out[:sent]
        except (BlockingIOError, InterruptedError):
            pass
        except OSError:
            self._drop(client)
            return
        if client.out:
            self._selector.modify(client.sock, selectors.EVENT_READ | selectors.EVENT_WRITE, client)
        elif client.closing:
            self._drop(client)
        else:
            self._selector.modify(client.sock, selectors.EVENT_READ, client)

    def _drop(self, client: _Client) -> None:
        fd = client.sock.fileno()
        if fd < 0:
            return
        self._clients.pop(fd, None)
        try:
            self._selector.unregister(client.sock)
        except (KeyError, ValueError):
            pass
        client.sock.close()


def _news(snapshot: dict) -> str:
    """The snapshot without what changes every poll: equal keys, nothing new to show."""
    trimmed = {k: v for k, v in snapshot.items() if k not in _VOLATILE}
    trimmed["gliders"] = [{k: v for k, v in g.items() if k not in _VOLATILE_GLIDER} for g in snapshot["gliders"]]
    return json.dumps(trimmed, sort_keys=True, default=str)


def socket_answers(path: Path) -> bool:
    """Does an engine answer on this socket? (A file alone may be a dead engine's.)"""
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.settimeout(2.0)
    try:
        s.connect(str(path))
        return True
    except OSError:
        return False
    finally:
        s.close()
