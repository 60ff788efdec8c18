"""A real OpenSSH server on 127.0.0.1 for tests and benchmarks: throwaway keys, this machine's files over SFTP.

Debian's `openssh-server` (.ci/run installs it). The server runs in the foreground
(`sshd -D -e -f /dev/null`) with every option on the command line, as the user the
tests run as (root in CI: then it needs the `sshd` account the package creates and
a root-owned /run/sshd). It serves the whole filesystem, so the "dockserver tree" is
any folder of this machine, written and read by the tests directly.

Faults it can play: its sessions killed (SIGKILL of the per-session processes, as a
crashed dockserver), a new host key (restarted on the same port), the client's key
removed from authorized_keys (read by sshd at each login), stopped (refused).
"""
from __future__ import annotations

import os
import pwd
import shutil
import signal
import socket
import subprocess
import threading
import time
from pathlib import Path

SSHD_CANDIDATES = ("/usr/sbin/sshd", "/usr/local/sbin/sshd")
START_TIMEOUT_S = 10.0


def find_sshd() -> str | None:
    for path in SSHD_CANDIDATES:
        if os.access(path, os.X_OK):
            return path
    return shutil.which("sshd")


def missing_reason() -> str | None:
    """Why a real sshd cannot run here, or None."""
    if find_sshd() is None:
        return "OpenSSH's sshd is not installed (Debian: apt-get install openssh-server)"
    if shutil.which("ssh-keygen") is None:
        return "ssh-keygen is not installed (Debian: apt-get install openssh-client)"
    return None


def keygen(path: Path) -> None:
    for p in (path, path.with_name(path.name + ".pub")):
        p.unlink(missing_ok=True)
    subprocess.run(["ssh-keygen", "-q", "-t", "ed25519", "-N", "", "-C", "genios-test", "-f", str(path)],
                   check=True, capture_output=True, timeout=30)
    path.chmod(0o600)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Sshd:
    """One sshd on 127.0.0.1, its keys and its known_hosts line, in `workdir`."""

    def __init__(self, workdir: Path):
        self.dir = Path(workdir)
        self.dir.mkdir(parents=True, exist_ok=True)
        self.binary = find_sshd()
        self.host_key = self.dir / "host_ed25519"
        self.client_key = self.dir / "client_ed25519"
        self.authorized_keys = self.dir / "authorized_keys"
        self.known_hosts = self.dir / "known_hosts"
        self.user = pwd.getpwuid(os.geteuid()).pw_name
        keygen(self.host_key)
        keygen(self.client_key)
        self.authorize()
        self.port: int | None = None
        self.proc: subprocess.Popen | None = None
        self.log: list[str] = []

    # -- keys --------------------------------------------------------------------------

    def authorize(self) -> None:
        self.authorized_keys.write_text(self.client_key.with_name(self.client_key.name + ".pub").read_text())

    def revoke(self) -> None:
        """The dockserver's admin removed GENIoS's key from authorized_keys."""
        self.authorized_keys.write_text("")

    def pin_host_key(self, *relay_ports: int) -> None:
        """known_hosts: this server's key, for its port and the ports of relays in front of it."""
        public = self.host_key.with_name(self.host_key.name + ".pub").read_text().split()
        self.known_hosts.write_text("".join(f"[127.0.0.1]:{port} {public[0]} {public[1]}\n"
                                            for port in (self.port, *relay_ports)))

    # -- the server --------------------------------------------------------------------

    def start(self, port: int | None = None) -> "Sshd":
        if os.geteuid() == 0:
            Path("/run/sshd").mkdir(mode=0o755, exist_ok=True)   # sshd's privilege-separation folder
        for attempt in range(5):
            self.port = port or free_port()
            if self._spawn():
                if not self.known_hosts.exists():
                    self.pin_host_key()
                return self
            if port is not None:
                time.sleep(0.2)     # the same port, wanted back: wait for it to be free
        raise RuntimeError(f"sshd did not start: {' | '.join(self.log[-5:])}")

    def _spawn(self) -> bool:
        options = {
            "ListenAddress": "127.0.0.1", "Port": str(self.port), "HostKey": str(self.host_key),
            "PidFile": str(self.dir / "sshd.pid"), "AuthorizedKeysFile": str(self.authorized_keys),
            "StrictModes": "no", "PasswordAuthentication": "no", "KbdInteractiveAuthentication": "no",
            "UsePAM": "no", "PermitRootLogin": "prohibit-password", "Subsystem": "sftp internal-sftp",
            "MaxStartups": "100", "LogLevel": "INFO",
        }
        argv = [self.binary, "-D", "-e", "-f", "/dev/null"]
        for key, value in options.items():
            argv += ["-o", f"{key}={value}"]
        self.log = []
        listening = threading.Event()
        self.proc = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                     stderr=subprocess.PIPE, text=True, start_new_session=True)

        def drain(stream, lines=self.log):
            for line in stream:
                lines.append(line.rstrip())
                if "Server listening on" in line:
                    listening.set()
            listening.set()

        threading.Thread(target=drain, args=(self.proc.stderr,), daemon=True).start()
        listening.wait(START_TIMEOUT_S)
        if self.proc.poll() is None and any("Server listening on" in line for line in self.log):
            return True
        self._terminate()
        return False

    def restart_with_new_host_key(self) -> None:
        """The dockserver reinstalled (or someone in between): same port, another key; known_hosts kept."""
        self.stop()
        keygen(self.host_key)
        self.start(self.port)

    def stop(self) -> None:
        """The listener and every session go: new connections are refused."""
        self.kill_sessions()
        self._terminate()

    def _terminate(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5)

    def sessions(self) -> list[int]:
        """The per-connection processes under the listener (a killed listener leaves them running)."""
        if self.proc is None:
            return []
        parents: dict[int, int] = {}
        for entry in os.listdir("/proc"):
            if entry.isdigit():
                try:
                    fields = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
                except OSError:
                    continue
                parents[int(entry)] = int(fields[1])
        found, frontier = [], {self.proc.pid}
        while frontier:
            children = {pid for pid, ppid in parents.items() if ppid in frontier}
            found += sorted(children)
            frontier = children
        return found

    def kill_sessions(self) -> int:
        """SIGKILL every session: the dockserver's sshd crashed mid-transfer. Returns how many died."""
        pids = self.sessions()
        for pid in pids:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        return len(pids)

    def settings(self, **overrides) -> dict:
        """The `ssh:` mapping of a GENIoS config for this server."""
        out = {"host": "127.0.0.1", "port": self.port, "user": self.user, "key_file": str(self.client_key),
               "known_hosts": str(self.known_hosts)}
        out.update(overrides)
        return out
