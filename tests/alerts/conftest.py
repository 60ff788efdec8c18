"""Real receivers for alerts: an SMTP server (aiosmtpd, STARTTLS and a login), an HTTP server, a black hole
(the last two in tests/alerts/receivers.py, shared with bench_alerts.py).

Everything listens on 127.0.0.1. The SMTP server's certificate comes from a throwaway
CA (trustme) that the e-mail channel is told to trust with `ca_file`, exactly as a team
with a private mail server would configure it. Each receiver records what arrived and
when (time.monotonic), so tests can say what arrived, in what order, and that nothing
arrived twice.
"""
from __future__ import annotations

import json
import logging
import ssl
import time
from dataclasses import dataclass, field
from email import message_from_bytes, policy
from pathlib import Path

import pytest

from tests.alerts.receivers import WAIT_S, BlackHole, WebhookServer, free_port, wait_until  # noqa: F401
from tests.engine.conftest import real_logs, site  # noqa: F401 - the engine tests' dockserver site, shared

SMTP_USER, SMTP_PASSWORD = "genios", "correct horse battery staple"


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


@pytest.fixture
def webhook_server():
    server = WebhookServer()
    try:
        yield server
    finally:
        server.close()


@pytest.fixture
def black_hole():
    hole = BlackHole()
    try:
        yield hole
    finally:
        hole.close()
