"""`gliders[].dockserver.sfmc`: how to reach a dockserver through SFMC's web API, and which URLs may carry its secret."""
from __future__ import annotations

import ipaddress
from typing import Mapping
from urllib.parse import urlsplit

from pydantic import Field

from engine.schema import ConfigPath, Number, SchemaModel, Text, Whole, cross_checked

LOOPBACK_NAMES = ("localhost",)


def _sfmc_choices(data: Mapping) -> list:
    found = []
    for key in ("client_id", "secret"):
        given = [k for k in (f"{key}_env", f"{key}_file") if data.get(k) is not None]
        if len(given) != 1:
            found.append(((f"{key}_env",), f"give exactly one of {key}_env and {key}_file (where the "
                                           f"{key.replace('_', ' ')} is; never the value itself)"))
    url = data.get("url")
    if isinstance(url, str) and url.strip():
        why = url_problem(url.strip())
        if why:
            found.append((("url",), why))
    return found


class SfmcSettings(SchemaModel):
    """The dockserver is behind Slocum Fleet Mission Control's web API (see README, "The dockserver behind SFMC")."""

    url: Text = Field(description="the API's base address, https://HOST/sfmc/api; plain http only to this machine "
                                  "(127.0.0.1, ::1), with a warning")
    client_id_env: Text | None = Field(None, description="the environment variable holding the API client id "
                                                         "(or client_id_file)")
    client_id_file: ConfigPath | None = Field(None, description="a file holding the API client id alone")
    secret_env: Text | None = Field(None, description="the environment variable holding the API secret "
                                                      "(or secret_file); it never reaches a log or the journal")
    secret_file: ConfigPath | None = Field(None, description="a file holding the API secret alone (mode 600)")
    ca_file: ConfigPath | None = Field(None, description="a CA bundle (PEM) to trust for the server's certificate "
                                                         "instead of the system's")
    timeout_s: Number = Field(15.0, ge=1, le=120, description="the longest any one API operation (sign-in, a "
                                                              "listing, a download, an upload) may take before it "
                                                              "is given up and the glider marked degraded")
    full_listing_every: Whole = Field(30, ge=1, le=10_000, description="polls between listings of a whole folder; "
                                                                       "between them only files changed since the "
                                                                       "last listing's newest time are asked for")

    _choices = cross_checked(_sfmc_choices)

    def build(self):
        from engine.dockserver.sfmc_settings import SfmcConfig

        return SfmcConfig(url=self.url.rstrip("/"), client_id_env=self.client_id_env,
                          client_id_file=self.client_id_file, secret_env=self.secret_env,
                          secret_file=self.secret_file, ca_file=self.ca_file, timeout_s=self.timeout_s,
                          full_listing_every=self.full_listing_every)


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
