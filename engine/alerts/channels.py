"""How the engine calls a pilot: e-mail over SMTP, an HTTP webhook, or a command.

Each channel sends one alert per `send()` call, within its `timeout_s`, and either
returns a short receipt ("250 accepted", "HTTP 200") or raises `DeliveryError` with one
line a pilot can act on. It never retries (engine.alerts.delivery does, with backoff)
and never runs on the engine's cycle threads.

Secrets (an SMTP password, a webhook URL with a token in it) are read when a message is
sent, from the file or the environment variable the configuration names, so rotating
one needs no restart; they never appear in an error, a log line or the journal.
"""
from __future__ import annotations

import json
import os
import smtplib
import socket
import ssl
import urllib.error
import urllib.parse
import urllib.request
from dataclasses import dataclass
from email.message import EmailMessage
from email.utils import formatdate, make_msgid
from pathlib import Path

from engine.alerts.alert import Alert
from engine.alerts.runner import run_bounded

USER_AGENT = "GENIoS-alerts/1"
_ERROR_TAIL = 300   # characters of a command's stderr or a server's answer kept in an error


class DeliveryError(Exception):
    """One delivery attempt failed: one line saying why."""


def _read_secret(what: str, path: Path | None, env: str | None) -> str:
    if env is not None:
        value = os.environ.get(env)
        if not value:
            raise DeliveryError(f"the environment variable {env} holding the {what} is not set")
        return value.strip()
    try:
        value = Path(path).read_text(encoding="utf-8").strip()
    except OSError as exc:
        raise DeliveryError(f"cannot read the {what} file {path}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise DeliveryError(f"the {what} file {path} is not UTF-8 text") from None
    if not value:
        raise DeliveryError(f"the {what} file {path} is empty")
    return value


def _tls_context(ca_file: Path | None) -> ssl.SSLContext:
    context = ssl.create_default_context()
    if ca_file is not None:
        try:
            context.load_verify_locations(cafile=str(ca_file))
        except (OSError, ssl.SSLError) as exc:
            raise DeliveryError(f"cannot load the CA file {ca_file}: {getattr(exc, 'strerror', None) or exc}") \
                from None
    return context


def _one_line(text: str) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= _ERROR_TAIL else text[:_ERROR_TAIL - 3] + "..."


@dataclass(frozen=True)
class _Channel:
    name: str
    kinds: frozenset
    timeout_s: float

    def takes(self, kind: str) -> bool:
        return kind in self.kinds


@dataclass(frozen=True)
class EmailChannel(_Channel):
    to: tuple[str, ...] = ()
    from_address: str = ""
    host: str = ""
    port: int = 587
    security: str = "starttls"
    username: str | None = None
    password_file: Path | None = None
    password_env: str | None = None
    ca_file: Path | None = None

    type = "email"

    def describe(self) -> str:
        how = {"starttls": "STARTTLS", "tls": "TLS", "none": "no encryption"}[self.security]
        return f"e-mail to {', '.join(self.to)} via {self.host}:{self.port} ({how})"

    def problem(self) -> str | None:
        """What would stop every delivery, known before sending (a missing password)."""
        try:
            if self.username is not None:
                _read_secret("SMTP password", self.password_file, self.password_env)
            if self.ca_file is not None:
                _tls_context(self.ca_file)
        except DeliveryError as exc:
            return str(exc)
        return None

    def message(self, alert: Alert) -> EmailMessage:
        msg = EmailMessage()
        msg["Subject"] = alert.subject
        msg["From"] = self.from_address
        msg["To"] = ", ".join(self.to)
        msg["Date"] = formatdate(alert.time.timestamp(), usegmt=True)
        msg["Message-ID"] = make_msgid("genios")
        if alert.id is not None:
            msg["X-GENIoS-Alert-Id"] = str(alert.id)
        # The text a pilot reads first; the JSON below it for whatever files the mail.
        msg.set_content(f"{alert.text}\n\n{json.dumps(alert.to_json(), indent=2)}\n")
        return msg

    def send(self, alert: Alert) -> str:
        password = _read_secret("SMTP password", self.password_file, self.password_env) \
            if self.username is not None else None
        context = _tls_context(self.ca_file) if self.security != "none" else None
        where = f"{self.host}:{self.port}"
        try:
            if self.security == "tls":
                smtp = smtplib.SMTP_SSL(self.host, self.port, timeout=self.timeout_s, context=context)
            else:
                smtp = smtplib.SMTP(self.host, self.port, timeout=self.timeout_s)
            with smtp:
                smtp.ehlo()
                if self.security == "starttls":
                    smtp.starttls(context=context)
                    smtp.ehlo()
                if password is not None:
                    smtp.login(self.username, password)
                refused = smtp.send_message(self.message(alert))
        except smtplib.SMTPAuthenticationError as exc:
            raise DeliveryError(f"{where}: login as {self.username} refused ({exc.smtp_code})") from None
        except smtplib.SMTPNotSupportedError as exc:
            raise DeliveryError(f"{where}: {_one_line(exc)}") from None
        except smtplib.SMTPRecipientsRefused as exc:
            raise DeliveryError(f"{where}: every recipient refused: {', '.join(exc.recipients)}") from None
        except smtplib.SMTPResponseException as exc:
            raise DeliveryError(f"{where}: {exc.smtp_code} {_one_line(exc.smtp_error.decode('utf-8', 'replace'))}") \
                from None
        except ssl.SSLError as exc:
            raise DeliveryError(f"{where}: TLS failed: {_one_line(exc.reason or exc)}") from None
        except (smtplib.SMTPException, OSError) as exc:
            raise DeliveryError(f"{where}: {_one_line(_os_error(exc, self.timeout_s))}") from None
        if refused:
            return f"accepted by {where}, but refused for {', '.join(refused)}"
        return f"accepted by {where}"


@dataclass(frozen=True)
class WebhookChannel(_Channel):
    url: str | None = None
    url_env: str | None = None
    url_file: Path | None = None
    ca_file: Path | None = None

    type = "webhook"

    def describe(self) -> str:
        if self.url is not None:
            parts = urllib.parse.urlsplit(self.url)
            return f"webhook POST to {parts.scheme}://{parts.netloc}{parts.path}"
        return f"webhook POST to the URL in ${self.url_env}" if self.url_env else \
            f"webhook POST to the URL in {self.url_file}"

    def problem(self) -> str | None:
        try:
            self._url()
            if self.ca_file is not None:
                _tls_context(self.ca_file)
        except DeliveryError as exc:
            return str(exc)
        return None

    def _url(self) -> str:
        url = self.url if self.url is not None else _read_secret("webhook URL", self.url_file, self.url_env)
        if not url.lower().startswith(("http://", "https://")):
            raise DeliveryError("the webhook URL does not start with http:// or https://")
        return url

    def send(self, alert: Alert) -> str:
        url = self._url()
        # Only the host is ever shown: the rest of a webhook URL is often its secret.
        where = urllib.parse.urlsplit(url).netloc
        body = json.dumps(alert.to_json()).encode("utf-8")
        request = urllib.request.Request(url, data=body, method="POST", headers={
            "Content-Type": "application/json", "User-Agent": USER_AGENT})
        context = _tls_context(self.ca_file) if url.lower().startswith("https://") else None
        try:
            with urllib.request.urlopen(request, timeout=self.timeout_s, context=context) as response:
                response.read(4096)
                return f"HTTP {response.status} from {where}"
        except urllib.error.HTTPError as exc:
            raise DeliveryError(f"{where}: HTTP {exc.code} {_one_line(exc.reason)}") from None
        except urllib.error.URLError as exc:
            raise DeliveryError(f"{where}: {_one_line(_os_error(exc.reason, self.timeout_s))}") from None
        except (OSError, ValueError) as exc:
            raise DeliveryError(f"{where}: {_one_line(_os_error(exc, self.timeout_s))}") from None


@dataclass(frozen=True)
class CommandChannel(_Channel):
    run: tuple[str, ...] = ()

    type = "command"

    def describe(self) -> str:
        return "command " + " ".join(self.run)

    def problem(self) -> str | None:
        return None

    def send(self, alert: Alert) -> str:
        body = json.dumps(alert.to_json()).encode("utf-8") + b"\n"
        try:
            done = run_bounded(list(self.run), body, self.timeout_s)
        except FileNotFoundError:
            raise DeliveryError(f"cannot run {self.run[0]}: no such program") from None
        except PermissionError:
            raise DeliveryError(f"cannot run {self.run[0]}: permission denied") from None
        except OSError as exc:
            raise DeliveryError(f"cannot run {self.run[0]}: {exc.strerror or exc}") from None
        if done.status is None:
            raise DeliveryError(f"{self.run[0]} did not finish within {self.timeout_s:g} s (killed)")
        if done.status != 0:
            said = _one_line(done.stderr.decode("utf-8", "replace")) or "no message"
            raise DeliveryError(f"{self.run[0]} exited with status {done.status}: {said}")
        return f"{self.run[0]} exited 0"


def _os_error(exc, timeout_s: float) -> str:
    if isinstance(exc, (socket.timeout, TimeoutError)):
        return f"no answer within {timeout_s:g} s"
    if isinstance(exc, ConnectionRefusedError):
        return "connection refused"
    if isinstance(exc, socket.gaierror):
        return f"unknown host ({exc.strerror or exc})"
    if isinstance(exc, OSError) and exc.strerror:
        return exc.strerror
    return str(exc) or type(exc).__name__
