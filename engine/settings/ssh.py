"""`gliders[].dockserver.ssh`: how to reach a dockserver over SSH and SFTP, and the record the connection reads."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from pydantic import Field

from engine.schema import ConfigPath, Number, SchemaModel, Text, Whole, field_defaults


class SshSettings(SchemaModel):
    """The dockserver is another machine: reach it over SSH and SFTP (see README, "The dockserver over SSH")."""

    host: Text = Field(description="the dockserver's host name or address")
    port: Whole = Field(22, ge=1, le=65535, description="its SSH port")
    user: Text = Field(description="the account GENIoS logs in as; it must be able to write `<path>/<name>/to-glider` "
                                   "and create `.genios-staging` beside it")
    key_file: ConfigPath = Field(description="the private key GENIoS logs in with, without a passphrase (the engine "
                                             "runs unattended); no agent and no other key is tried")
    known_hosts: ConfigPath = Field(description="the dockserver's pinned host key, an OpenSSH known_hosts file "
                                                "(`ssh-keyscan -p PORT HOST`, fingerprint checked with the "
                                                "dockserver's administrator); an unknown or changed key is refused")
    timeout_s: Number = Field(15.0, ge=1, le=120, description="the longest any dockserver operation (connect, list, "
                                                              "read, upload) may take before the connection is "
                                                              "dropped and rebuilt; also each network wait's timeout")
    reconnect_max_s: Number = Field(10.0, ge=1, le=3600, description="after failures, reconnecting waits 1 s, 2 s, "
                                                                     "4 s ... (jittered) up to this long; at most "
                                                                     "poll_interval_s, a dockserver that comes back is "
                                                                     "flown again within two polls")

    def build(self) -> SshConfig:
        return SshConfig(host=self.host, port=self.port, user=self.user, key_file=self.key_file,
                         known_hosts=self.known_hosts, timeout_s=self.timeout_s, reconnect_max_s=self.reconnect_max_s)


_DEFAULT = field_defaults(SshSettings)


@dataclass(frozen=True)
class SshConfig:
    """How to reach a dockserver over SSH (gliders[].dockserver.ssh)."""

    host: str
    user: str
    key_file: Path            # on this machine
    known_hosts: Path         # on this machine
    port: int = _DEFAULT["port"]
    timeout_s: float = _DEFAULT["timeout_s"]
    reconnect_max_s: float = _DEFAULT["reconnect_max_s"]

    @property
    def where(self) -> str:
        return f"{self.user}@{self.host}" + (f":{self.port}" if self.port != 22 else "")

    @property
    def known_hosts_name(self) -> str:
        """The host as OpenSSH writes it in known_hosts."""
        return self.host if self.port == 22 else f"[{self.host}]:{self.port}"
