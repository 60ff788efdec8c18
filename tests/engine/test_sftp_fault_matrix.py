"""Every fault, at every step of a cycle, against a real sshd: no hang, no partial goto file, back within two polls.

Two gliders fly through two real OpenSSH servers: `unit_1033` through a TCP relay
(tests/tcp_relay.py) that plays the link faults, `unit_1034` straight to a healthy
server. Each cell of the matrix:

1. a first real surfacing: both gliders get a verified goto file (the "old" one);
2. the second real surfacing: the fault strikes unit_1033's cycle at one step
   (connect, list, read, stage, rename, verify: the SFTP call of that step is about to
   go out when the fault is made real: the relay freezes, the server's session is
   SIGKILLed, its disk fills, ...);
3. checks: every dockserver call returned within its deadline and the cycle soon
   after; unit_1033's to-glider holds exactly one file, the old goto or the new one
   whole (never a part, never a temp file); unit_1034 was flown as if nothing happened;
4. the fault clears; within two polls unit_1033's new plan is in to-glider, verified,
   and its outage is over.

Faults that only a new connection meets (connection refused, a changed host key, the
key removed from authorized_keys) strike at "connect" before the cycle, and at the
later steps as the server going away mid-cycle (its sessions killed) and coming back
that way. A full disk (a 1 MB tmpfs holding the glider's folder) strikes at "stage";
a read-only folder (a read-only bind mount when the tests run as root, who ignores
chmod; chmod 555 otherwise) at "stage" (staging) and "rename" (to-glider).

The cells of one fault run side by side (each with its own servers, relay, tree and
engine), so the whole matrix takes about as long as its slowest cells.
"""
from __future__ import annotations

import hashlib
import os
import subprocess
import threading
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import paramiko
import pytest
import yaml

from engine.config import load_config
from engine.dockserver.deadline import ConnectionOwner
from engine.run.loop import Engine
from tests.engine.conftest import LATER_LOG, REAL_LOG, Site

pytestmark = pytest.mark.slow

A, B = "unit_1033", "unit_1034"
GOTO = "goto_l10.ma"
STEPS = ("connect", "list", "read", "stage", "rename", "verify")
TIMEOUT_S = 2.0         # ssh.timeout_s: every call's deadline
POLL_S = 1.0            # poll_interval_s (and reconnect_max_s)
SLACK_S = 1.0           # scheduling on a busy 2-core machine; a hang would be far beyond it


# ------------------------------------------------------------------------------ striking at a step


def _peer_port(sftp) -> int | None:
    try:
        return sftp.get_channel().get_transport().getpeername()[1]
    except Exception:  # noqa: BLE001
        return None


class Steps:
    """Wraps paramiko's SFTP calls: the cell whose relay a call goes through is told which step it is."""

    def __init__(self, monkeypatch):
        self.cells: dict[int, "Cell"] = {}
        self.calls: dict[int, list[tuple[str, float]]] = {}   # thread id -> (what, seconds) of each deadline call
        original = {name: getattr(paramiko.SFTPClient, name)
                    for name in ("stat", "listdir_attr", "open", "posix_rename")}

        def wrap(name):
            def call(sftp, path, *args, **kwargs):
                cell = self.cells.get(_peer_port(sftp))
                if cell is not None:
                    cell.reached(name, str(path), args)
                return original[name](sftp, path, *args, **kwargs)
            return call

        for name in original:
            monkeypatch.setattr(paramiko.SFTPClient, name, wrap(name))
        run = ConnectionOwner.run

        def timed(owner, job, *, what, deadline_s):
            started = time.monotonic()
            try:
                return run(owner, job, what=what, deadline_s=deadline_s)
            finally:
                self.calls.setdefault(threading.get_ident(), []).append((what, time.monotonic() - started))

        monkeypatch.setattr(ConnectionOwner, "run", timed)


def step_of(name: str, path: str, args: tuple, renamed: bool) -> str | None:
    if name == "listdir_attr" and path.endswith(f"/{A}"):
        return "connect"            # the first call of a new session: its folders checked
    if name == "stat" and path.endswith(f"/{A}/logs"):
        return "list"
    if name == "open" and f"/{A}/logs/" in path:
        return "read"
    if name == "open" and "/.genios-staging/" in path and path.rsplit("/", 1)[1].startswith(GOTO + "."):
        return "stage"
    if name == "posix_rename" and args and str(args[0]).endswith(f"/to-glider/{GOTO}"):
        return "rename"
    if name == "stat" and path.endswith(f"/to-glider/{GOTO}") and renamed:
        return "verify"
    return None


# ------------------------------------------------------------------------------ the faults


def _mount(*argv: str) -> None:
    subprocess.run(["mount", *argv], check=True, capture_output=True, timeout=30)


def _umount(path: Path) -> None:
    subprocess.run(["umount", "-l", str(path)], capture_output=True, timeout=30)


@dataclass(frozen=True)
class Fault:
    name: str
    strike: Callable[["Cell"], None]             # at the step, in the call's thread
    clear: Callable[["Cell"], None]
    steps: tuple[str, ...] = STEPS
    before_connect: Callable[["Cell"], None] | None = None   # the "connect" cell: before the cycle's connect
    error_expected: bool = True


def _settle():
    time.sleep(0.1)     # the relay's pumps act within a tick


def _gone(cell, then: Callable[["Cell"], None]):
    """The server goes away mid-cycle and comes back with the fault."""
    then(cell)
    cell.sshd_a.kill_sessions()


def _fill(cell):
    filler = cell.site_a.ds / A / "filler"
    with open(filler, "wb") as f:
        try:
            while True:
                f.write(b"\0" * 65536)
                f.flush()
        except OSError:
            pass


def _read_only(cell, folder: str):
    path = cell.site_a.ds / A / folder
    if os.geteuid() == 0:
        _mount("--bind", str(path), str(path))
        _mount("-o", "remount,bind,ro", str(path))
        cell.cleanups.append(lambda: _umount(path))
    else:
        path.chmod(0o555)
        cell.cleanups.append(lambda: path.chmod(0o755))


def _writable(cell):
    while cell.cleanups:
        cell.cleanups.pop()()


FAULTS = {
    "black-hole link": Fault("black-hole link", lambda c: c.relay.freeze(), lambda c: c.relay.forward()),
    "reset": Fault("reset", lambda c: (c.relay.reset(), _settle()), lambda c: c.relay.forward()),
    "closed connection": Fault("closed connection", lambda c: (c.relay.close(), _settle()),
                               lambda c: c.relay.forward()),
    "2 KB/s link": Fault("2 KB/s link", lambda c: c.relay.throttle(2048), lambda c: c.relay.forward(),
                         error_expected=False),
    "session killed": Fault("session killed", lambda c: c.sshd_a.kill_sessions(), lambda c: None),
    "connection refused": Fault("connection refused", lambda c: _gone(c, lambda c: c.relay.refuse()),
                                lambda c: c.relay.forward(), before_connect=lambda c: c.relay.refuse()),
    "host key changed": Fault("host key changed", lambda c: c.sshd_a.restart_with_new_host_key(),
                              lambda c: c.sshd_a.pin_host_key(c.relay.port),
                              before_connect=lambda c: c.sshd_a.restart_with_new_host_key()),
    "key removed": Fault("key removed", lambda c: _gone(c, lambda c: c.sshd_a.revoke()),
                         lambda c: c.sshd_a.authorize(), before_connect=lambda c: c.sshd_a.revoke()),
    "disk full": Fault("disk full", _fill, lambda c: (c.site_a.ds / A / "filler").unlink(), steps=("stage",)),
    "read-only folder": Fault("read-only folder",
                              lambda c: _read_only(c, ".genios-staging" if c.step == "stage" else "to-glider"),
                              _writable, steps=("stage", "rename")),
}

LINK_FAULTS_AT_CONNECT = {"black-hole link", "reset", "closed connection", "2 KB/s link"}


# ------------------------------------------------------------------------------ one cell


class Cell:
    def __init__(self, root: Path, fault: Fault, step: str, sshd_a, sshd_b, relay, steps: Steps):
        self.fault, self.step = fault, step
        self.sshd_a, self.sshd_b, self.relay = sshd_a, sshd_b, relay
        self.cleanups: list[Callable[[], None]] = []
        self.struck = False
        self.armed = False
        self._renamed = False
        self.problems: list[str] = []
        ds = root / "ds"
        if fault.name == "disk full":
            (ds / A).mkdir(parents=True)
            _mount("-t", "tmpfs", "-o", "size=1m", "tmpfs", str(ds / A))
            self.cleanups.append(lambda: _umount(ds / A))
        self.site_a, self.site_b = Site(root, A), Site(root, B)
        sshd_a.pin_host_key(relay.port)
        gliders = []
        for name, server, port in ((A, sshd_a, relay.port), (B, sshd_b, sshd_b.port)):
            self.site_a.write_config(mode="autonomous", name=name, dockserver={
                "path": str(ds), "ssh": server.settings(port=port, timeout_s=TIMEOUT_S, reconnect_max_s=POLL_S)})
            gliders.append(yaml.safe_load(self.site_a.config.read_text())["gliders"][0])
        data = yaml.safe_load(self.site_a.config.read_text())
        data.update(gliders=gliders, poll_interval_s=POLL_S)
        self.site_a.config.write_text(yaml.safe_dump(data, sort_keys=False))
        steps.cells[relay.port] = self
        self.engine: Engine | None = None

    def reached(self, name: str, path: str, args: tuple) -> None:
        if name == "posix_rename" and args and str(args[0]).endswith(f"/to-glider/{GOTO}"):
            self._renamed = True
        if self.armed and not self.struck and step_of(name, path, args, self._renamed) == self.step:
            self.struck = True
            self.fault.strike(self)

    def expect(self, ok: bool, what: str) -> None:
        if not ok:
            self.problems.append(what)

    def to_glider(self, site: Site) -> tuple[list[str], str | None]:
        folder = site.ds / site.glider / "to-glider"
        names = sorted(os.listdir(folder))
        return names, hashlib.sha256((folder / GOTO).read_bytes()).hexdigest() if GOTO in names else None

    def last_plan(self, glider: str):
        return self.engine.journal.plans(glider)[-1]

    def run(self, calls: dict, logs: list[Path]) -> None:
        me = threading.get_ident()
        self.engine = engine = Engine(load_config(self.site_a.config)).open()
        glider_a, glider_b = engine.gliders
        try:
            for site in (self.site_a, self.site_b):
                site.drop_log(logs[0])
            for g in (glider_a, glider_b):
                first = g.cycle()
                if first.error or not first.uploads:
                    raise AssertionError(f"{g.name}'s first cycle did not upload: {first.error}")
            old = self.last_plan(A).sha256
            for site in (self.site_a, self.site_b):
                site.drop_log(logs[1])
            time.sleep(POLL_S)

            # -- the faulted cycle -------------------------------------------------------
            if self.step == "connect":
                glider_a.close()         # the cycle opens a new session...
                before = self.fault.before_connect
                if before is not None:
                    before(self)          # ...and meets a server that refuses it
                    self.struck = True
                elif self.fault.name in LINK_FAULTS_AT_CONNECT:
                    self.fault.strike(self)   # ...over a link already broken
                    self.struck = True
            self.armed, self._renamed = True, False
            calls[me] = []
            started = time.monotonic()
            faulted = glider_a.cycle()
            took = time.monotonic() - started
            self.armed = False
            report_b = glider_b.cycle()
            ended = time.monotonic()
            self.expect(self.struck, f"the fault never struck: step {self.step} was not reached")
            longest = max((s for _, s in calls[me]), default=0.0)
            self.expect(longest <= TIMEOUT_S + SLACK_S, f"a dockserver call took {longest:.1f} s "
                                                         f"(deadline {TIMEOUT_S} s)")
            self.expect(took <= 3 * TIMEOUT_S + SLACK_S, f"unit_1033's cycle took {took:.1f} s")
            if self.fault.error_expected:
                self.expect(faulted.error is not None, "unit_1033's faulted cycle reported no error")
            if faulted.error is not None:
                self.expect("\n" not in faulted.error, f"a multi-line error: {faulted.error!r}")
            self.check_to_glider(old, "after the fault")
            if self.fault.name == "host key changed" and self.step == "connect":
                self.expect(self.to_glider(self.site_a)[1] == old, "uploaded to a server with a changed host key")
            _, b_sha = self.to_glider(self.site_b)
            self.expect(report_b.error is None and b_sha == self.last_plan(B).sha256
                        and self.last_plan(B).state == "verified",
                        f"unit_1034 was not flown: {report_b.error}")

            # -- the fault clears: back within two polls --------------------------------------
            self.fault.clear(self)
            recovered = None
            for poll in (1, 2):
                time.sleep(max(0.0, ended + POLL_S - time.monotonic()))
                report = glider_a.cycle()
                ended = time.monotonic()
                self.check_to_glider(old, f"during recovery poll {poll}")
                if report.error is None:
                    recovered = poll
                    break
            self.expect(recovered is not None, f"not recovered within two polls: {report.error}")
            if recovered:
                plan = self.last_plan(A)
                self.expect(len(engine.journal.plans(A)) == 2, "the second surfacing was not planned")
                self.expect(plan.state == "verified" and self.to_glider(self.site_a)[1] == plan.sha256,
                            f"after recovery to-glider does not hold the verified new plan (plan {plan.state})")
                self.expect(engine.journal.open_outage(A) is None, "the outage is still open")
        finally:
            _writable(self)
            engine.close()

    def check_to_glider(self, old: str, when: str) -> None:
        """Exactly one file: the old goto or the whole new one (a plan's text the journal holds)."""
        names, digest = self.to_glider(self.site_a)
        plans = self.engine.journal.plans(A)
        new = {p.sha256 for p in plans if p.id != plans[0].id}
        self.expect(names == [GOTO], f"{when}: to-glider holds {names}")
        self.expect(digest == old or digest in new, f"{when}: to-glider holds a goto file that is no plan's (partial?)")


@pytest.fixture
def steps(monkeypatch):
    return Steps(monkeypatch)


def _mounts_work(tmp_path: Path) -> str | None:
    probe = tmp_path / "mount-probe"
    probe.mkdir()
    try:
        _mount("-t", "tmpfs", "-o", "size=64k", "tmpfs", str(probe))
    except (subprocess.CalledProcessError, OSError) as exc:
        return f"mount -t tmpfs does not work here ({getattr(exc, 'stderr', b'') or exc!s})"
    _umount(probe)
    return None


@pytest.mark.parametrize("fault", list(FAULTS))
def test_every_step_of_a_cycle_rides_out(fault, tmp_path, make_sshd, make_relay, steps, real_logs):
    assert [p.name for p in real_logs] == [REAL_LOG, LATER_LOG]
    f = FAULTS[fault]
    if f.name == "disk full":
        why = _mounts_work(tmp_path)
        if why is not None:
            pytest.skip(f"{why}: a full remote disk needs a tiny tmpfs")
    healthy = make_sshd()
    cells = []
    for step in f.steps:
        server = make_sshd()
        cells.append(Cell(tmp_path / step, f, step, server, healthy, make_relay(server.port), steps))
    crashes: dict[str, str] = {}

    def fly(cell: Cell) -> None:
        try:
            cell.run(steps.calls, real_logs)
        except Exception:  # noqa: BLE001 - reported with the cell's name below
            crashes[cell.step] = traceback.format_exc()

    threads = [threading.Thread(target=fly, args=(c,), name=f"cell-{c.step}") for c in cells]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    report = [f"{fault} at {c.step}: {p}" for c in cells for p in c.problems]
    report += [f"{fault} at {step}: crashed\n{tb}" for step, tb in crashes.items()]
    report += [f"{fault} at {t.name}: still running" for t in threads if t.is_alive()]
    assert not report, "\n".join(report)
