"""SFMC's web API over HTTPS (httpx): sign-in, one request at a time, its failures in one line.

- Every request has httpx's timeouts (connect, read, write, pool: `timeout_s`) and runs
  inside the backend's per-call deadline (`engine.dockserver.deadline`), so a server
  that drips a byte a second is still given up in time.
- HTTPS checks the server's certificate against the system's CAs, or `ca_file`'s
  alone. Plain HTTP is refused by the configuration except to this machine.
- A 401 signs in once more and asks again (a refused request did nothing); a second
  401 is the credentials' fault. A 429 waits what `x-rate-limit-retry-after-milliseconds`
  says (at most `MAX_RATE_WAIT_S`) when that fits in the call's time, else the call
  fails and no request for this glider goes out before that time (`RateLimits`).
- A request that changes something (PUT, DELETE) and whose answer never came has an
  unknown outcome: `OutcomeUnknown`, never sent again here (the backend reads the
  folder to decide).
- The secret and the token never leave this module in any text: errors say the status
  and what was being done, never a body or a header. httpx's own loggers are silenced
  (they would print every URL at INFO).
"""
from __future__ import annotations

import json
import logging
import ssl
import threading
import time
from dataclasses import dataclass
from urllib.parse import quote

from engine.dockserver.base import DockserverError, RemoteFileError, RemoteFileMissing
from engine.dockserver.sfmc_settings import Secret, SfmcConfig

log = logging.getLogger("genios.engine")

MAX_RATE_WAIT_S = 60.0          # a 429 asking for longer is taken as asking for this
DEFAULT_RATE_WAIT_S = 1.0       # a 429 without the header
RATE_HEADER = "x-rate-limit-retry-after-milliseconds"
MAX_JSON_BYTES = 4 << 20        # a listing page of 20 entries is a few kB


class OutcomeUnknown(DockserverError):
    """A PUT or DELETE was sent and no answer came: it may or may not have been done."""


class LinkFailure(DockserverError):
    """The server did not answer properly (no connection, a timeout, a 5xx, an unreadable answer)."""


class RateLimited(LinkFailure):
    """The server asked to wait longer than this call may."""


def _quiet_httpx() -> None:
    for name in ("httpx", "httpcore"):
        quiet = logging.getLogger(name)
        if not any(isinstance(h, logging.NullHandler) for h in quiet.handlers):
            quiet.addHandler(logging.NullHandler())
        quiet.propagate = False


class RateLimits:
    """When the server next accepts a request for a glider (monotonic), shared by the backends rebuilt for it."""

    def __init__(self) -> None:
        self._until: dict[tuple, float] = {}
        self._lock = threading.Lock()

    def wait_left(self, key: tuple) -> float:
        with self._lock:
            return max(0.0, self._until.get(key, 0.0) - time.monotonic())

    def hold(self, key: tuple, seconds: float) -> None:
        with self._lock:
            self._until[key] = max(self._until.get(key, 0.0), time.monotonic() + seconds)


RATE_LIMITS = RateLimits()


class _Tokens:
    """Bearer tokens by (server, credentials' source): every glider of one SFMC signs in once, not each."""

    def __init__(self) -> None:
        self._tokens: dict[tuple, Secret] = {}
        self._lock = threading.Lock()

    def get(self, key: tuple) -> Secret | None:
        with self._lock:
            return self._tokens.get(key)

    def put(self, key: tuple, token: Secret) -> None:
        with self._lock:
            self._tokens[key] = token

    def drop(self, key: tuple, token: Secret | None) -> None:
        with self._lock:
            if token is None or self._tokens.get(key) is token:
                self._tokens.pop(key, None)


TOKENS = _Tokens()


@dataclass
class Answer:
    status: int
    body: bytes
    date: str | None        # the server's Date header
    retry_after: str | None = None


class SfmcApi:
    """One glider's view of the API. Used only from its backend's owner thread (`close` from any)."""

    def __init__(self, cfg: SfmcConfig, glider: str) -> None:
        import httpx

        _quiet_httpx()
        self.cfg = cfg
        self.glider = glider
        self.where = cfg.where
        self.rate_key = (cfg.url, glider)
        self.token_key = (cfg.url, cfg.client_id_env, str(cfg.client_id_file), cfg.secret_env, str(cfg.secret_file))
        self.requests: dict[str, int] = {}      # what was asked, by kind: for `dockserver check` and benchmarks
        self.deadline: float | None = None      # monotonic end of the call being run (set by the backend)
        try:
            verify = ssl.create_default_context(cafile=str(cfg.ca_file) if cfg.ca_file else None)
        except (OSError, ssl.SSLError) as exc:
            raise DockserverError(f"{self.where}: cannot read CA file {cfg.ca_file}: "
                                  f"{getattr(exc, 'strerror', None) or exc} (dockserver.sfmc.ca_file)") from None
        t = cfg.timeout_s
        self._http = httpx.Client(base_url=cfg.url, verify=verify, follow_redirects=False, trust_env=False,
                                  timeout=httpx.Timeout(t, connect=t, read=t, write=t, pool=t),
                                  headers={"User-Agent": "GENIoS", "Accept": "application/json"})

    def close(self) -> None:
        self._http.close()

    # -- addresses ---------------------------------------------------------------------

    def path(self, *parts: str) -> str:
        return "/" + "/".join(quote(p, safe="") for p in parts)

    # -- signing in --------------------------------------------------------------------

    def sign_in(self) -> Secret:
        client_id, secret = self.cfg.client_id(), self.cfg.secret()
        body = json.dumps({"clientId": client_id.reveal(), "secret": secret.reveal()}).encode()
        answer = self._send("POST", "/signin", "signing in", content=body, changes=False, signing_in=True,
                            headers={"Content-Type": "application/json"})
        if answer.status in (400, 401, 403):
            raise DockserverError(f"{self.where}: signing in: the server refused the client id and secret "
                                  f"({answer.status}); check dockserver.sfmc.client_id_* and secret_*")
        self._check(answer, "signing in")
        try:
            token = json.loads(answer.body.decode("utf-8")).get("token")
        except (UnicodeDecodeError, ValueError, AttributeError):
            token = None
        if not isinstance(token, str) or not token.strip():
            raise LinkFailure(f"{self.where}: signing in: the answer holds no token (is {self.cfg.url} SFMC's API?)")
        secret_token = Secret(token.strip())
        TOKENS.put(self.token_key, secret_token)
        return secret_token

    # -- requests ----------------------------------------------------------------------

    def call(self, method: str, path: str, what: str, *, params=None, files=None, changes: bool = False,
             limit: int = MAX_JSON_BYTES) -> Answer:
        """One request, signed in; 401 and a short 429 handled; the answer for any other status.

        Raises LinkFailure for no answer, a 5xx or a long 429; OutcomeUnknown when `changes`
        and the request may have been done without an answer.
        """
        wait = RATE_LIMITS.wait_left(self.rate_key)
        if wait > 0:
            # worded the same each time: an outage's new symptoms are said, the same one is not
            raise RateLimited(f"{self.where}: {what}: the server asked to wait (rate limit, 429); "
                              f"no request for {self.glider} until that wait is over")
        signed_again = False
        while True:
            token = TOKENS.get(self.token_key) or self.sign_in()
            answer = self._send(method, path, what, params=params, files=files, changes=changes, limit=limit,
                                headers={"Authorization": "Bearer " + token.reveal()})
            if answer.status == 401 and not signed_again:
                TOKENS.drop(self.token_key, token)      # expired: sign in once more, ask again
                signed_again = True
                continue
            if answer.status == 401:
                TOKENS.drop(self.token_key, None)
                raise DockserverError(f"{self.where}: {what}: refused (401) right after signing in again: "
                                      "the client may not use this glider")
            if answer.status == 429:
                seconds = self._rate_wait(answer)
                left = None if self.deadline is None else self.deadline - time.monotonic()
                if left is not None and seconds < left - min(2.0, left / 4):
                    time.sleep(seconds)                 # a short wait fits in this call: ask again
                    continue
                RATE_LIMITS.hold(self.rate_key, seconds)
                raise RateLimited(f"{self.where}: {what}: the server asked to wait {seconds:.1f} s (rate limit, "
                                  f"429); no request for {self.glider} before then")
            return answer

    def _rate_wait(self, answer) -> float:
        try:
            ms = float(answer.retry_after)
        except (TypeError, ValueError):
            return DEFAULT_RATE_WAIT_S
        if ms != ms or ms < 0:
            return DEFAULT_RATE_WAIT_S
        return min(MAX_RATE_WAIT_S, ms / 1000.0)

    def _send(self, method, path, what, *, params=None, files=None, content=None, headers=None,
              changes: bool, limit: int = MAX_JSON_BYTES, signing_in: bool = False) -> Answer:
        import httpx

        kind = "signin" if signing_in else f"{method} {path.split('/')[2] if path.count('/') > 1 else path}"
        self.requests[kind] = self.requests.get(kind, 0) + 1
        sent = False
        try:
            request = self._http.build_request(method, path, params=params, files=files, content=content,
                                               headers=headers)
            response = self._http.send(request, stream=True)
            sent = True
            try:
                body = bytearray()
                for chunk in response.iter_raw():
                    body += chunk
                    if len(body) > limit:
                        raise RemoteFileError(f"{self.where}: {what}: the answer is larger than {limit >> 10} kB: "
                                              "not read")
                    if self.deadline is not None and time.monotonic() > self.deadline:
                        raise httpx.ReadTimeout("deadline")
            finally:
                response.close()
        except httpx.HTTPError as exc:
            reached = sent or not isinstance(exc, (httpx.ConnectError, httpx.ConnectTimeout, httpx.PoolTimeout,
                                                   httpx.UnsupportedProtocol))
            line = f"{self.where}: {what}: {_why(exc, self.cfg.timeout_s)}"
            if changes and reached:
                raise OutcomeUnknown(line + " (sent, no answer: whether it was done is not known)") from None
            raise LinkFailure(line) from None
        answer = Answer(response.status_code, bytes(body), response.headers.get("date"),
                        response.headers.get(RATE_HEADER))
        if answer.status >= 500:
            if changes:
                raise OutcomeUnknown(f"{self.where}: {what}: the server failed ({answer.status} "
                                     f"{response.reason_phrase}): whether it was done is not known")
            raise LinkFailure(f"{self.where}: {what}: the server failed ({answer.status} {response.reason_phrase})")
        return answer

    def _check(self, answer: Answer, what: str, *, name: str | None = None) -> Answer:
        """Turn a refusal into the error a backend raises (404 missing, other 4xx one file's trouble)."""
        status = answer.status
        if 200 <= status < 300:
            return answer
        if status == 404:
            raise RemoteFileMissing(f"{self.where}: {what}: not there (404)")
        if status == 403:
            raise RemoteFileError(f"{self.where}: {what}: permission denied (403)")
        if 300 <= status < 400:
            raise LinkFailure(f"{self.where}: {what}: the server redirects ({status}): is "
                              f"{self.cfg.url} the API's base address (https://HOST/sfmc/api)?")
        raise RemoteFileError(f"{self.where}: {what}: refused ({status})")

    def json(self, answer: Answer, what: str):
        self._check(answer, what)
        if not answer.body.strip():
            raise LinkFailure(f"{self.where}: {what}: the server answered 200 with nothing in it")
        try:
            return json.loads(answer.body.decode("utf-8"))
        except (UnicodeDecodeError, ValueError):
            raise LinkFailure(f"{self.where}: {what}: the answer is not JSON") from None


def _why(exc, timeout_s: float) -> str:
    import httpx

    if isinstance(exc, httpx.TimeoutException):
        return f"no answer within {timeout_s:g} s"
    if isinstance(exc, httpx.ConnectError):
        text = str(exc)
        if "CERTIFICATE_VERIFY_FAILED" in text or "certificate" in text.lower():
            return ("the server's certificate is not trusted (signed by a CA the system does not know? set "
                    "dockserver.sfmc.ca_file)")
        return f"cannot connect ({' '.join(text.split())[:120] or 'refused'})"
    if isinstance(exc, httpx.RemoteProtocolError):
        return "the server closed the connection without a whole answer"
    if isinstance(exc, (httpx.ReadError, httpx.WriteError)):
        return "the connection broke"
    return " ".join(str(exc).split())[:120] or type(exc).__name__
