"""A small TCP relay for link faults between GENIoS and a real sshd (toxiproxy is not installable here).

    relay = Relay(sshd.port)        # GENIoS connects to 127.0.0.1:relay.port
    relay.freeze()                  # black hole: nothing more goes through, no error either
    relay.throttle(2048)            # a 2 KB/s link, each way
    relay.reset()                   # every connection reset (RST), now and while the mode lasts
    relay.close()                   # every connection closed cleanly (FIN), likewise
    relay.refuse()                  # nobody listens: new connections refused (live ones go on)
    relay.forward()                 # healthy again

It counts the bytes it carried each way (`up`: client to server, `down`), which is
what a poll costs on the wire (SSH framing included, TCP/IP headers not).
"""
from __future__ import annotations

import select
import socket
import struct
import threading
import time

TICK_S = 0.02


class Relay:
    def __init__(self, target_port: int, target_host: str = "127.0.0.1", port: int = 0):
        self.target = (target_host, target_port)
        self.mode = "forward"
        self.rate_bps = 0.0
        self.up = self.down = 0
        self.accepted = 0           # connections that reached the relay
        self._lock = threading.Lock()
        self._pairs: list[tuple[socket.socket, socket.socket]] = []
        self._stopped = False
        self._listener = self._listen(port)
        self.port = self._listener.getsockname()[1]
        self._acceptor = threading.Thread(target=self._accept, name="relay-accept", daemon=True)
        self._acceptor.start()

    # -- faults -------------------------------------------------------------------------

    def forward(self) -> None:
        if self._listener is None:
            self._listener = self._listen(self.port)
        self.mode = "forward"

    def freeze(self) -> None:
        self.mode = "freeze"

    def throttle(self, rate_bps: float) -> None:
        self.rate_bps = float(rate_bps)
        self.mode = "throttle"

    def reset(self) -> None:
        self.mode = "reset"

    def close(self) -> None:
        self.mode = "close"

    def refuse(self) -> None:
        self.mode = "refuse"
        listener, self._listener = self._listener, None
        if listener is not None:
            listener.close()
            # The acceptor's select() keeps the socket listening until it returns.
            time.sleep(3 * TICK_S)

    def counted(self) -> int:
        return self.up + self.down

    def stop(self) -> None:
        self._stopped = True
        self.refuse()
        with self._lock:
            pairs, self._pairs = self._pairs, []
        for a, b in pairs:
            _abort(a)
            _abort(b)

    # -- the plumbing -------------------------------------------------------------------------

    @staticmethod
    def _listen(port: int) -> socket.socket:
        s = socket.socket()
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        s.bind(("127.0.0.1", port))
        s.listen(64)
        return s

    def _accept(self) -> None:
        while not self._stopped:
            listener = self._listener
            if listener is None:
                time.sleep(TICK_S)
                continue
            try:
                ready, _, _ = select.select([listener], [], [], TICK_S)
                if not ready or listener is not self._listener:
                    continue
                client, _ = listener.accept()
            except (OSError, ValueError):
                continue    # closed under us (refuse)
            self.accepted += 1
            if self.mode in ("reset", "close"):
                (_abort if self.mode == "reset" else _shut)(client)
                continue
            try:
                server = socket.create_connection(self.target, timeout=5)
            except OSError:
                _abort(client)
                continue
            with self._lock:
                self._pairs.append((client, server))
            threading.Thread(target=self._pump, args=(client, server), name="relay-pump", daemon=True).start()

    def _pump(self, client: socket.socket, server: socket.socket) -> None:
        other = {client: server, server: client}
        credit = {client: 0.0, server: 0.0}
        last = time.monotonic()
        try:
            while not self._stopped:
                mode = self.mode
                if mode in ("reset", "close"):
                    for s in (client, server):
                        (_abort if mode == "reset" else _shut)(s)
                    return
                now = time.monotonic()
                dt, last = now - last, now
                if mode == "freeze":
                    time.sleep(TICK_S)
                    continue
                throttled = mode == "throttle"
                if throttled:
                    for s in credit:   # at most a quarter second's worth banked
                        credit[s] = min(credit[s] + self.rate_bps * dt, self.rate_bps / 4)
                wanted = [s for s in (client, server) if not throttled or credit[s] >= 1]
                if not wanted:
                    time.sleep(TICK_S)
                    continue
                ready, _, _ = select.select(wanted, [], [], TICK_S)
                for s in ready:
                    n = 65536 if not throttled else max(1, int(credit[s]))
                    data = s.recv(n)
                    if not data:
                        for t in (client, server):
                            _shut(t)
                        return
                    if s is client:     # counted before it is passed on: a reader never sees it uncounted
                        self.up += len(data)
                    else:
                        self.down += len(data)
                    other[s].sendall(data)
                    if throttled:
                        credit[s] -= len(data)
        except OSError:
            for s in (client, server):
                _abort(s)
        finally:
            with self._lock:
                if (client, server) in self._pairs:
                    self._pairs.remove((client, server))


def _close(s: socket.socket, *, reset: bool) -> None:
    """Close whatever state the socket is in: with `reset`, an RST (SO_LINGER 0), so the peer sees
    'connection reset'; else shut down both ways first, so the peer sees an orderly end."""
    try:
        if reset:
            s.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
        else:
            s.shutdown(socket.SHUT_RDWR)
    except OSError:
        pass
    try:
        s.close()
    except OSError:
        pass


def _abort(s: socket.socket) -> None:
    _close(s, reset=True)


def _shut(s: socket.socket) -> None:
    _close(s, reset=False)
