"""How to reach a dockserver through SFMC's web API, and its credentials, which never show.

`dockserver: {sfmc: {url, client_id_env | client_id_file, secret_env | secret_file, ca_file}}`.
The configuration names where the client id and secret are (an environment variable
or a file), never the values: a config file is copied, mailed and committed. They are
read when the backend signs in, and a `Secret` prints as `***` whatever formats it
(a repr in a traceback, an f-string in an error line).
"""
from __future__ import annotations

import ipaddress
import os
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import urlsplit

from engine.dockserver.base import DockserverError
from engine.files import read_regular_file

MAX_SECRET_FILE_BYTES = 4096
LOOPBACK_NAMES = ("localhost",)


class Secret:
    """A credential: its value only through `.reveal()`, never through str() or repr()."""

    __slots__ = ("_value",)

    def __init__(self, value: str) -> None:
        self._value = value

    def reveal(self) -> str:
        return self._value

    def __repr__(self) -> str:
        return "Secret(***)"

    __str__ = __repr__


@dataclass(frozen=True)
class SfmcConfig:
    """gliders[].dockserver.sfmc, built. Holds where the credentials are, not what they are."""

    url: str                       # the API's base, e.g. https://sfmc.example.org/sfmc/api (no trailing /)
    client_id_env: str | None = None
    client_id_file: Path | None = None
    secret_env: str | None = None
    secret_file: Path | None = None
    ca_file: Path | None = None    # a CA bundle to trust instead of the system's
    timeout_s: float = 15.0
    full_listing_every: int = 30   # polls between listings of a whole folder (the rest list only what changed)

    @property
    def where(self) -> str:
        parts = urlsplit(self.url)
        return f"SFMC {parts.hostname}" + (f":{parts.port}" if parts.port else "")

    @property
    def plain_http(self) -> bool:
        return urlsplit(self.url).scheme == "http"

    def client_id(self) -> Secret:
        return _credential(self.client_id_env, self.client_id_file, "client id", "client_id")

    def secret(self) -> Secret:
        return _credential(self.secret_env, self.secret_file, "secret", "secret")


def _credential(env: str | None, file: Path | None, what: str, key: str) -> Secret:
    if env is not None:
        value = os.environ.get(env)
        if value is None or not value.strip():
            raise DockserverError(f"SFMC {what}: environment variable {env} is not set "
                                  f"(dockserver.sfmc.{key}_env)")
        return Secret(value.strip())
    try:
        data = read_regular_file(file, MAX_SECRET_FILE_BYTES)
    except FileNotFoundError:
        raise DockserverError(f"SFMC {what}: file {file} does not exist (dockserver.sfmc.{key}_file)") from None
    except OSError as exc:
        raise DockserverError(f"SFMC {what}: cannot read {file}: {exc.strerror or type(exc).__name__} "
                              f"(dockserver.sfmc.{key}_file)") from None
    try:
        value = data.decode("utf-8").strip()
    except UnicodeDecodeError:
        raise DockserverError(f"SFMC {what}: {file} is not UTF-8 text (dockserver.sfmc.{key}_file)") from None
    if not value or "\n" in value:
        raise DockserverError(f"SFMC {what}: {file} must hold the {what} alone, on one line "
                              f"(dockserver.sfmc.{key}_file)")
    return Secret(value)


def url_problem(url: str) -> str | None:
    """Why `url` cannot be SFMC's API base, or None. Plain HTTP only to this machine."""
    try:
        parts = urlsplit(url)
        parts.port   # noqa: B018 - raises on a bad port
    except ValueError as exc:
        return f"{url!r} is not a URL: {exc}"
    if parts.scheme not in ("https", "http") or not parts.hostname:
        return f"{url!r} must be https://HOST/sfmc/api (the API's base address)"
    if parts.query or parts.fragment or parts.username or parts.password:
        return f"{url!r} must be the API's base address alone (no query, fragment or user name: " \
               "credentials go in client_id_*/secret_*)"
    if parts.scheme == "http" and not is_loopback(parts.hostname):
        return (f"{url!r}: plain http sends the secret and every goto file readable by anyone on the way; "
                "only an address of this machine (127.0.0.1, ::1, localhost) may use it: use https")
    return None


def is_loopback(host: str) -> bool:
    if host.lower() in LOOPBACK_NAMES:
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False
