"""The engine's control socket: `<state_dir>/engine.sock`, owner-only, a bounded number of clients.

One thread serves every client with `selectors` (non-blocking sockets, a write buffer
each), so a client that stops reading holds up nobody: its buffer grows to
MAX_CLIENT_BUFFER and then it is dropped.

Nothing a client does may cost the engine more than its share. At most `client_cap()`
clients are served (a quarter of the descriptor limit at most: the cycles need the
rest); one more is sent one `reject` line saying why and closed, and a spell of
refusals is logged once. When the process is out of descriptors anyway, the listener
rests a second (a reserve descriptor lets the waiting client be told why) instead of
spinning on EMFILE. A connection that says no hello within HELLO_WAIT_S is let go, so
idle sockets cannot hold the places. A client's snapshot requests are coalesced (one
snapshot per turn of the loop however many it asked for), at most MAX_IN_FLIGHT of its
commands wait for the engine at once, and each turn reads at most 64 KB from it. Who
asked for a command is the socket's peer (`engine.control.peer`), whatever the client
says.

The engine's main thread hands events over through `on_event` (its sink) and command
answers come back on the engine's Futures; both wake the server's thread through a
socket pair.

A client gets: the server's hello; after its own hello, the events after the id it
names (replayed from the journal), a snapshot, then every event and a new snapshot
whenever the picture changed (an event, a health file rewritten with news). Commands
go to the engine's queue (`Engine.submit`), whose one-line answer comes back as ack or
reject with the command's id. Nothing a client sends can raise out of this thread.
"""
from __future__ import annotations

import errno
import json
import logging
import os
import queue
import resource
import selectors
import socket
import threading
import time
from pathlib import Path

from engine.journal import events as ev
from engine.control import protocol as p
from engine.control.peer import peer_of, who_did_it
from engine.control.snapshot import build_snapshot
from engine.errors import StartupError
from engine.journal.store import Journal

log = logging.getLogger("genios.engine")

SNAPSHOT_CHECK_S = 2.0              # how often the health files are looked at for news to send
MAX_CLIENT_BUFFER = 8 * 1024 * 1024  # unsent bytes a client may owe before it is dropped
MAX_REPLAY = 1000                   # events replayed to a client coming back (the snapshot has the rest)
MAX_CLIENTS = 64                    # served at once (the TUI, a few CLI commands); more are told why and closed
MAX_IN_FLIGHT = 8                   # commands of one client waiting for the engine's answer at once
ACCEPTS_PER_TURN = 64               # connections taken off the backlog per turn, so a flood never starves the served
ACCEPT_PAUSE_S = 1.0                # out of descriptors: the listener rests this long before trying again
LISTEN_BACKLOG = 256                # a burst of connections waits here while the loop refuses or serves them
READ_BYTES = 65536                  # read from one client per turn at most
HELLO_WAIT_S = 10.0                 # a connection silent this long holds a place someone else may need
_NO_DESCRIPTORS = (errno.EMFILE, errno.ENFILE, errno.ENOBUFS, errno.ENOMEM)
# Fields that change on every poll without anything a pilot sees changing: not news on their own.
_VOLATILE = ("time",)
_VOLATILE_GLIDER = ("last_cycle",)


class SocketInUse(Exception):
    """Another live engine serves this state folder's socket (it flies other gliders of the folder)."""


def client_cap() -> int:
    """MAX_CLIENTS, or a quarter of the process's descriptor limit when that is lower."""
    soft, _ = resource.getrlimit(resource.RLIMIT_NOFILE)
    if soft == resource.RLIM_INFINITY:
        return MAX_CLIENTS
    return max(2, min(MAX_CLIENTS, soft // 4))


class _Spell:
    """A trouble that comes back at every turn (clients refused, no descriptors): logged as it starts and ends."""

    def __init__(self, starts: str, ends: str):
        self.starts, self.ends = starts, ends
        self.count = 0

    def happened(self) -> None:
        self.count += 1
        if self.count == 1:
            log.warning("control socket: %s", self.starts)

    def over(self) -> None:
        if self.count:
            log.info("control socket: %s (%d in all)", self.ends, self.count)
            self.count = 0


class _Client:
    def __init__(self, sock: socket.socket, number: int, peer: str):
        self.sock = sock
        self.name = f"client {number}"
        self.peer = peer                # who the kernel says is at the other end: the journal's `by`
        self.in_flight = 0              # commands sent to the engine, not yet answered
        self.wants_snapshot = False     # asked for one (or said hello) since the last sent: one per turn
        self.reader = p.LineReader()
        self.out = bytearray()
        self.said_hello = False
        self.cursor = 0                 # the id of the last event this client was sent
        self.closing = False            # close once the buffer is written
        self.since = time.monotonic()   # connected at: one that never says hello is let go (HELLO_WAIT_S)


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
        self.cap = client_cap()
        self._full = _Spell(f"{self.cap} clients connected, the most this engine serves: refusing more, each told why",
                            "taking clients again after refusing some")
        self._starved = _Spell(f"out of file descriptors: cannot take clients now (the listener rests "
                               f"{ACCEPT_PAUSE_S:g} s at a time)",
                               "taking clients again after running out of descriptors")
        self._resume_at: float | None = None        # the listener resting (out of descriptors) until then
        self._reserve: int | None = None            # one descriptor kept back, to tell a client why it is refused
        self._last_error: tuple | None = None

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
        listener.listen(LISTEN_BACKLOG)
        listener.setblocking(False)
        self._listener = listener
        self._reserve = _reserve_descriptor()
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
            if self._resume_at is None:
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
        if self._reserve is not None:
            os.close(self._reserve)
            self._reserve = None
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
                self._resume_listening_if_rested()
                wait = SNAPSHOT_CHECK_S if self._resume_at is None else \
                    max(0.0, min(SNAPSHOT_CHECK_S, self._resume_at - time.monotonic()))
                ready = self._selector.select(timeout=wait)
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
                # Asked-for snapshots before the engine's answers: a client's hello gets its
                # picture before the ack of a command it sent at once (the engine may have it already).
                self._send_asked_snapshots()
                self._answer_commands()
                self._let_go_of_the_silent()
                had_events = self._send_events()
                if had_events or time.monotonic() - self._checked_at >= SNAPSHOT_CHECK_S:
                    self._send_snapshot_if_changed(force=had_events)
            except Exception as exc:  # noqa: BLE001 - the socket must outlive any one bad moment
                # Once per kind of fault, and a rest after it: a fault that repeats must not
                # spin this thread or fill the log (258,649 tracebacks in 45 s, once).
                key = (type(exc).__name__, str(exc))
                if key != self._last_error:
                    self._last_error = key
                    log.exception("control socket: unexpected error (serving on; the same again is not logged)")
                else:
                    log.debug("control socket: the same unexpected error again: %s: %s", *key)
                self._stop.wait(0.1)

    # --- taking clients ---------------------------------------------------------------------

    def _accept(self) -> None:
        for _ in range(ACCEPTS_PER_TURN):
            try:
                sock, _ = self._listener.accept()
            except (BlockingIOError, InterruptedError):
                return
            except OSError as exc:
                self._cannot_accept(exc)
                return
            self._starved.over()
            if len(self._clients) >= self.cap:
                self._full.happened()
                _refuse(sock, f"the engine serves {self.cap} clients already, the most it takes: try again later")
                continue
            self._full.over()
            self._welcome(sock)

    def _welcome(self, sock: socket.socket) -> None:
        sock.setblocking(False)
        self._numbers += 1
        client = _Client(sock, self._numbers, peer_of(sock))
        self._clients[sock.fileno()] = client
        self._selector.register(sock, selectors.EVENT_READ, client)
        names = [g.name for g in self.engine.chosen]
        self._send(client, p.encode("hello", protocol=p.PROTOCOL_VERSION, engine_pid=os.getpid(), gliders=names,
                                    clock_rate=self.clock_rate))

    def _cannot_accept(self, exc: OSError) -> None:
        if exc.errno not in _NO_DESCRIPTORS:
            return      # that connection's own trouble (ECONNABORTED...): the next one is taken next turn
        self._starved.happened()
        if self._reserve is not None:
            # The reserve frees one descriptor: the client waiting is told why, not left hanging.
            os.close(self._reserve)
            self._reserve = None
            try:
                sock, _ = self._listener.accept()
            except OSError:
                pass
            else:
                _refuse(sock, "the engine is out of file descriptors: try again later")
            self._reserve = _reserve_descriptor()
        # The listener stays readable while the backlog holds connections: rest it, or this thread spins.
        self._selector.unregister(self._listener)
        self._resume_at = time.monotonic() + ACCEPT_PAUSE_S

    def _resume_listening_if_rested(self) -> None:
        if self._resume_at is not None and time.monotonic() >= self._resume_at:
            self._resume_at = None
            self._selector.register(self._listener, selectors.EVENT_READ, "accept")
            if self._reserve is None:
                self._reserve = _reserve_descriptor()

    def _let_go_of_the_silent(self) -> None:
        """Connections that never said hello are told why and closed: idle sockets must not fill the cap."""
        if not self._clients:
            return
        too_old = time.monotonic() - HELLO_WAIT_S
        for client in [c for c in self._clients.values() if not c.said_hello and not c.closing and c.since < too_old]:
            self._reject(client, p.ProtocolError(f"no hello within {HELLO_WAIT_S:g} s: closing"))
            client.closing = True
            self._flush(client)

    def _drain_wake(self) -> None:
        try:
            while self._wake_r.recv(4096):
                pass
        except (BlockingIOError, InterruptedError):
            pass

    def _read(self, client: _Client) -> None:
        try:
            data = client.sock.recv(READ_BYTES)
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
            message = item if isinstance(item, p.ProtocolError) else p.parse_client_line(item)
            if isinstance(message, p.ProtocolError):
                self._reject(client, message)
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
            client.name = f"{str(message.get('client') or 'client')[:40]} ({client.name}, {client.peer})"
            self._replay(client, message.get("after"))
            client.wants_snapshot = True
            return
        if not client.said_hello:
            self._reject(client, p.ProtocolError(f"{kind} before hello: say hello first", message.get("id")))
            return
        if kind == "snapshot":
            client.wants_snapshot = True    # sent at the end of this turn: one however many were asked
            return
        name = message["name"]
        if client.in_flight >= MAX_IN_FLIGHT:
            self._reject(client, p.ProtocolError(f"{name}: {MAX_IN_FLIGHT} commands of this connection already wait "
                                                 "for the engine's answer: wait for them", message["id"]))
            return
        args = dict(message.get("args") or {})
        args["by"] = who_did_it(client.peer, args.get("by"))
        client.in_flight += 1
        future = self.engine.submit(name, message.get("glider"), **args)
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
            client.in_flight -= 1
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

    def _send_asked_snapshots(self) -> None:
        """One snapshot, built once, to every client that asked for one (or said hello) this turn."""
        asking = [c for c in self._clients.values() if c.wants_snapshot]
        if not asking:
            return
        line, _ = self._current_snapshot()
        for client in asking:
            client.wants_snapshot = False
            self._send(client, line)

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


def _refuse(sock: socket.socket, reason: str) -> None:
    """One line saying why, then the connection closed: never a client left waiting in silence."""
    try:
        sock.setblocking(False)
        sock.send(p.encode("reject", id=None, reason=reason))
    except OSError:
        pass
    finally:
        sock.close()


def _reserve_descriptor() -> int | None:
    try:
        return os.open(os.devnull, os.O_RDONLY | os.O_CLOEXEC)
    except OSError:
        return None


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
