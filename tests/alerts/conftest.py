"""Real receivers for alerts: an SMTP server (aiosmtpd, STARTTLS and a login), an HTTP server, a black hole.

Everything listens on 127.0.0.1. The SMTP server's certificate comes from a throwaway
CA (trustme) that the e-mail channel is told to trust with `ca_file`, exactly as a team
with a private mail server would configure it. Each receiver records what arrived and
when (time.monotonic), so tests can say what arrived, in what order, and that nothing
arrived twice.
"""
from __future__ import annotations

import json
import logging
import socket
import ssl
import threading
import time
from dataclasses import dataclass, field
from email import message_from_bytes, policy
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

import pytest

from tests.engine.conftest import real_logs, site  # noqa: F401 - the engine tests' dockserver site, shared

WAIT_S = 30.0   # an upper bound for a delivery that should happen at once; never a speed assertion
SMTP_USER, SMTP_PASSWORD = "genios", "correct horse battery staple"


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
class Mail:
    sender: str
    recipients: list[str]
    message: object          # email.message.EmailMessage
    arrived: float           # time.monotonic()

    @property
    def alert(self) -> dict:
        """The alert JSON the body carries below the pilot's text."""
        body = self.message.get_body(("plain",)).get_content()
        return json.loads(body[body.index("{"):])


@dataclass
class SmtpServer:
    host: str
    port: int
    ca_file: Path
    password_file: Path
    mails: list[Mail] = field(default_factory=list)
    logins: list[str] = field(default_factory=list)

    def channel(self, **over) -> dict:
        c = {"type": "email", "name": "night pilot mail", "host": self.host, "port": self.port,
             "to": ["pilot@example.org"], "from_address": "genios@example.org", "username": SMTP_USER,
             "password_file": str(self.password_file), "ca_file": str(self.ca_file), "timeout_s": 10}
        c.update(over)
        return c

    def alerts(self) -> list[dict]:
        return [m.alert for m in self.mails]


@pytest.fixture
def smtp_server(tmp_path):
    import trustme
    from aiosmtpd.controller import Controller
    from aiosmtpd.smtp import AuthResult, LoginPassword

    ca = trustme.CA()
    cert = ca.issue_cert("127.0.0.1", "localhost")
    server_context = ssl.create_default_context(ssl.Purpose.CLIENT_AUTH)
    cert.configure_cert(server_context)
    ca_file = tmp_path / "smtp-ca.pem"
    ca.cert_pem.write_to_path(str(ca_file))
    password_file = tmp_path / "smtp-password"
    password_file.write_text(SMTP_PASSWORD + "\n")
    server = SmtpServer("127.0.0.1", free_port(), ca_file, password_file)

    class Handler:
        async def handle_DATA(self, smtp, session, envelope):  # noqa: N802 (aiosmtpd's name)
            msg = message_from_bytes(envelope.original_content or envelope.content, policy=policy.default)
            server.mails.append(Mail(envelope.mail_from, list(envelope.rcpt_tos), msg, time.monotonic()))
            return "250 Message accepted for delivery"

    def authenticator(smtp, session, envelope, mechanism, auth_data):
        ok = isinstance(auth_data, LoginPassword) and auth_data.login.decode() == SMTP_USER \
            and auth_data.password.decode() == SMTP_PASSWORD
        if ok:
            server.logins.append(auth_data.login.decode())
        return AuthResult(success=ok, handled=False)

    logging.getLogger("mail.log").setLevel(logging.ERROR)   # aiosmtpd's own deprecation chatter
    controller = Controller(Handler(), hostname=server.host, port=server.port, tls_context=server_context,
                            require_starttls=True, auth_required=True, auth_require_tls=True,
                            authenticator=authenticator)
    controller.start()
    try:
        yield server
    finally:
        controller.stop()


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


@pytest.fixture
def webhook_server():
    server = WebhookServer()
    try:
        yield server
    finally:
        server.close()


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


@pytest.fixture
def black_hole():
    hole = BlackHole()
    try:
        yield hole
    finally:
        hole.close()
