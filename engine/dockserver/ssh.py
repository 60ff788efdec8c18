"""An SSH connection to a dockserver, as GENIoS allows it, and paramiko's failures in one line.

- Host keys are pinned: only the configured known_hosts file is read (never the
  system's or the user's), and a server whose key is not in it, or differs from it, is
  refused (`RejectPolicy`), with a line that says which host and what to do.
- One key file; no agent, no other keys looked for (a stale SSH_AUTH_SOCK can make a
  connect hang for ever).
- Every wait has a timeout: TCP connect, banner, key exchange, authentication,
  channel open, and each SFTP reply (`sftp.get_channel().settimeout`; without it an
  SFTP read on a black-holed link hangs on). The hard deadline around each call is
  `engine.dockserver.deadline`'s.
- Reconnection backs off: after n failures in a row the next attempt waits
  min(reconnect_max_s, 2^(n-1) s), jittered down to half, shared by every glider on
  the same server, so a dead dockserver is not hammered and a pilot's repeated
  `poll` does not turn into a connection storm.
"""
from __future__ import annotations

import errno
import logging
import random
import socket
import threading
import time
from dataclasses import dataclass

from engine.dockserver.base import DockserverError, RemoteFileError, RemoteFileMissing
from engine.files import read_regular_file
from engine.settings.ssh import SshConfig

MAX_KNOWN_HOSTS_BYTES = 4 << 20     # a pinned host or a few hundred: far below this


# ------------------------------------------------------------------------------ connecting


@dataclass
class Connection:
    client: object            # paramiko.SSHClient
    sftp: object              # paramiko.SFTPClient
    host_key: str             # "ssh-ed25519 SHA256:..." as the server showed it (and known_hosts pins it)


def _quiet_paramiko() -> None:
    # paramiko's transport thread logs each failure it meets with a traceback, which
    # Python prints on stderr when no handler is configured: GENIoS says it in one line.
    quiet = logging.getLogger("paramiko")
    if not quiet.handlers:
        quiet.addHandler(logging.NullHandler())
        quiet.propagate = False


def connect(cfg: SshConfig) -> Connection:
    """Log in and open SFTP; DockserverError (one line) when it cannot. Blocks up to a few timeouts."""
    import paramiko

    _quiet_paramiko()
    where = cfg.where
    try:
        key = paramiko.PKey.from_path(str(cfg.key_file))
    except FileNotFoundError:
        raise DockserverError(f"{where}: key file {cfg.key_file} does not exist (ssh.key_file)") from None
    except Exception as exc:  # noqa: BLE001 - paramiko and cryptography raise many kinds here
        # A protected key comes out as PasswordRequiredException, or as cryptography's TypeError.
        if isinstance(exc, paramiko.PasswordRequiredException) or "password" in str(exc).lower():
            raise DockserverError(f"{where}: key file {cfg.key_file} needs a passphrase: the engine runs unattended, "
                                  "give it a key of its own without one (ssh.key_file)") from None
        raise DockserverError(f"{where}: cannot read key file {cfg.key_file}: {_text(exc)} (ssh.key_file)") from None

    client = paramiko.SSHClient()
    try:
        # Checked as a small regular file first: paramiko would wait for ever on a named pipe.
        read_regular_file(cfg.known_hosts, MAX_KNOWN_HOSTS_BYTES).decode("utf-8")
        client.load_host_keys(str(cfg.known_hosts))
    except FileNotFoundError:
        raise DockserverError(f"{where}: known_hosts file {cfg.known_hosts} does not exist (ssh.known_hosts): "
                              "GENIoS talks only to a server whose host key is pinned there") from None
    except OSError as exc:
        raise DockserverError(f"{where}: cannot read known_hosts {cfg.known_hosts}: {_text(exc)}") from None
    except UnicodeDecodeError as exc:
        raise DockserverError(f"{where}: known_hosts file {cfg.known_hosts} is not UTF-8 text (at byte {exc.start}): "
                              "it must be an OpenSSH known_hosts file (ssh.known_hosts)") from None
    except Exception as exc:  # noqa: BLE001 - paramiko's parser raises several kinds on a damaged line
        raise DockserverError(f"{where}: known_hosts file {cfg.known_hosts} cannot be read as an OpenSSH "
                              f"known_hosts file: {_text(exc)} (ssh.known_hosts)") from None
    client.set_missing_host_key_policy(_refuse(cfg))
    t = cfg.timeout_s
    try:
        client.connect(cfg.host, cfg.port, username=cfg.user, pkey=key, allow_agent=False, look_for_keys=False,
                       timeout=t, banner_timeout=t, auth_timeout=t, channel_timeout=t)
        sftp = client.open_sftp()
        sftp.get_channel().settimeout(t)
        server_key = client.get_transport().get_remote_server_key()
    except BaseException as exc:
        client.close()
        if isinstance(exc, DockserverError):
            raise
        if isinstance(exc, Exception):
            raise DockserverError(connect_error(exc, cfg)) from None
        raise
    return Connection(client, sftp, f"{server_key.get_name()} {server_key.fingerprint}")


def _refuse(cfg: SshConfig):
    """paramiko's RejectPolicy, with a message a pilot can act on."""
    import paramiko

    class Refuse(paramiko.RejectPolicy):
        def missing_host_key(self, client, hostname, key) -> None:
            port = f"-p {cfg.port} " if cfg.port != 22 else ""
            raise DockserverError(
                f"{cfg.where}: the server's host key ({key.get_name()} {key.fingerprint}) is not in "
                f"{cfg.known_hosts}: refusing to connect; check that fingerprint with the dockserver's "
                f"administrator, then pin it (ssh-keyscan {port}{cfg.host} >> {cfg.known_hosts})")

    return Refuse()


def connect_error(exc: Exception, cfg: SshConfig) -> str:
    """One line for a failed connect (host key, key, refused, timeout, ...)."""
    import paramiko

    where = cfg.where
    if isinstance(exc, paramiko.BadHostKeyException):
        return (f"{where}: the server's host key has CHANGED ({exc.key.get_name()} {exc.key.fingerprint}; "
                f"{cfg.known_hosts} pins {exc.expected_key.get_name()} {exc.expected_key.fingerprint}): refusing to "
                "connect, nothing sent; if the dockserver was reinstalled, confirm the new fingerprint with its "
                f"administrator and replace its line in {cfg.known_hosts}")
    if isinstance(exc, paramiko.AuthenticationException):
        return (f"{where}: the server refused key {cfg.key_file} for user {cfg.user} (is its public key in "
                f"~{cfg.user}/.ssh/authorized_keys on the dockserver?)")
    if isinstance(exc, paramiko.ssh_exception.NoValidConnectionsError):
        return f"{where}: connection refused (is sshd running on the dockserver, is port {cfg.port} right?)"
    if isinstance(exc, socket.gaierror):
        return f"{where}: cannot resolve host {cfg.host!r}: {exc.strerror or exc}"
    # paramiko wraps what went wrong while it waited for the server's banner
    cause = exc.__context__ if "banner" in str(exc).lower() and exc.__context__ is not None else exc
    if isinstance(cause, (TimeoutError, socket.timeout)):
        return f"{where}: no SSH answer within {cfg.timeout_s:g} s (ssh.timeout_s)"
    if isinstance(cause, EOFError):
        return f"{where}: the server closed the connection before SSH began (is it sshd? is it overloaded?)"
    if isinstance(cause, ConnectionResetError):
        return f"{where}: connection reset before SSH began"
    return f"{where}: cannot connect: {_text(cause)}"


# ------------------------------------------------------------------------------ failures of a live session


def is_link_failure(exc: BaseException) -> bool:
    """True when the connection itself failed (drop it), False for one file's trouble (keep it)."""
    import paramiko

    if isinstance(exc, (EOFError, TimeoutError, ConnectionError, paramiko.SSHException, paramiko.sftp.SFTPError)):
        return True
    if isinstance(exc, OSError):
        # paramiko turns SFTP status replies into OSErrors with ENOENT, EACCES or no errno;
        # a socket's own errors carry theirs.
        return exc.errno not in (None, errno.ENOENT, errno.EACCES)
    return not isinstance(exc, (ValueError, UnicodeError))


def file_error(exc: OSError, what: str, after: str = "") -> RemoteFileError:
    """An SFTP status for one file: `what` is e.g. 'cannot read log /x/y.log', `after` ends the line."""
    if exc.errno == errno.ENOENT:
        return RemoteFileMissing(f"{what}: not there (it may have vanished){after}")
    if exc.errno == errno.EACCES:
        return RemoteFileError(f"{what}: permission denied{after}")
    why = _text(exc)
    if why.lower() == "failure":
        why = "the server said 'Failure' (SFTP has no finer word: a full disk, a quota, a read-only filesystem)"
    return RemoteFileError(f"{what}: {why}{after}")


def link_error(exc: BaseException, where: str, what: str, timeout_s: float | None = None) -> str:
    text = _text(exc)
    if isinstance(exc, TimeoutError) or text in ("timed out", "TimeoutError"):
        # worded as the call's deadline words it (engine.dockserver.deadline): the channel's
        # timeout and the deadline are the same length, and either may fire first
        text = "no answer in time" if timeout_s is None else f"no answer within {timeout_s:g} s"
    elif isinstance(exc, EOFError) or text in ("EOFError", "Server connection dropped"):
        text = "the server closed the connection"
    return f"{where}: {what}: {text} (connection dropped)"


def _text(exc: BaseException) -> str:
    if isinstance(exc, OSError) and exc.strerror:
        return exc.strerror
    text = " ".join(str(exc).split()).rstrip(": ")
    return text or type(exc).__name__


# ------------------------------------------------------------------------------ backing off


class Backoff:
    """Reconnection attempts to one server."""

    def __init__(self) -> None:
        self.failures = 0
        self.not_before = 0.0          # monotonic
        self.last_error = ""
        self._lock = threading.Lock()

    def refusal(self, where: str) -> str | None:
        """A one-line reason not to try now, or None (go ahead)."""
        with self._lock:
            if self.failures and time.monotonic() < self.not_before:
                return (f"{where}: waiting before reconnecting ({self.failures} failed attempt"
                        f"{'s' if self.failures != 1 else ''} in a row; last: {self.last_error})")
        return None

    def failed(self, error: str, cap_s: float) -> None:
        with self._lock:
            self.failures += 1
            self.last_error = error.partition(": ")[2] or error
            delay = min(cap_s, 2.0 ** (self.failures - 1)) * random.uniform(0.5, 1.0)
            self.not_before = time.monotonic() + delay

    def succeeded(self) -> None:
        with self._lock:
            self.failures, self.not_before, self.last_error = 0, 0.0, ""


_BACKOFFS: dict[tuple, Backoff] = {}
_BACKOFFS_LOCK = threading.Lock()


def backoff_for(cfg: SshConfig) -> Backoff:
    key = (cfg.host, cfg.port, cfg.user)
    with _BACKOFFS_LOCK:
        return _BACKOFFS.setdefault(key, Backoff())
