"""Real receivers for alerts, without pytest (the tests' fixtures and bench_alerts.py share them).

A real HTTP server that records each JSON POST (and can answer HTTP 500 for a while), and
a TCP black hole that accepts connections and never says a word (a dead mail server).
"""
from __future__ import annotations

import json
import socket
import threading
import time
from dataclasses import dataclass
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

WAIT_S = 30.0   # an upper bound for a delivery that should happen at once; never a speed assertion


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_until(predicate, timeout_s: float = WAIT_S, what: str = "it") -> None:
    end = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > end:
            raise AssertionError(f"{what} did not happen within {timeout_s:g} s")
        time.sleep(0.02)


@dataclass
class Post:
    path: str
    body: dict
    arrived: float


class WebhookServer:
    """A real HTTP server: records each JSON POST; `fail_next(n)` answers the next n with HTTP 500."""

    def __init__(self):
        self.posts: list[Post] = []
        self.refused = 0
        self._fail = 0
        self._lock = threading.Lock()
        outer = self

        class Handler(BaseHTTPRequestHandler):
            def do_POST(self):  # noqa: N802 (http.server's name)
                body = self.rfile.read(int(self.headers.get("Content-Length") or 0))
                with outer._lock:
                    failing = outer._fail > 0
                    if failing:
                        outer._fail -= 1
                        outer.refused += 1
                    else:
                        outer.posts.append(Post(self.path, json.loads(body), time.monotonic()))
                self.send_response(500 if failing else 200)
                self.send_header("Content-Type", "text/plain")
                self.end_headers()
                self.wfile.write(b"down for maintenance" if failing else b"ok")

            def log_message(self, *args):
                pass

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}/hooks/genios-secret-token"
        self.thread = threading.Thread(target=self.httpd.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)
        self.thread.start()

    def fail_next(self, n: int) -> None:
        with self._lock:
            self._fail = n

    def channel(self, **over) -> dict:
        c = {"type": "webhook", "name": "team chat", "url": self.url, "timeout_s": 10}
        c.update(over)
        return c

    def alerts(self) -> list[dict]:
        return [p.body for p in self.posts]

    def close(self) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()


class BlackHole:
    """A TCP server that accepts connections and never says a word (a dead or black-holed mail server)."""

    def __init__(self):
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(16)
        self.port = self.sock.getsockname()[1]
        self.accepted: list[socket.socket] = []
        self._closed = False
        self.thread = threading.Thread(target=self._accept, daemon=True)
        self.thread.start()

    def _accept(self):
        while not self._closed:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            self.accepted.append(conn)

    @property
    def holding(self) -> int:
        """Connections accepted and still held open (nothing was ever answered on them)."""
        return 0 if self._closed else len(self.accepted)

    def close(self):
        self._closed = True
        for c in self.accepted:
            c.close()
        self.sock.close()
