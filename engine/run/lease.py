"""One engine per glider on a dockserver: a lease kept beside the glider's to-glider folder.

The flock in the state folder (`engine.run.lock`) stops two engines sharing a state
folder; it cannot see an engine with another state folder, or on another computer,
pointed at the same dockserver. Such a pair would upload over each other and both
journals would say `verified`. So the engine that uploads holds the glider's lease on the
dockserver side: `<glider>/.genios-staging/lease.json` names the engine (its
journal's id, host, pid, state folder) and is refreshed while it runs. An engine that
finds another's live lease refuses to upload or withdraw and says who holds it;
a lease not refreshed for `ttl_s` is an engine that died, and may be taken over.

A lease is a file anyone can write, so it is doubted like any input. One whose
heartbeat is in the future (a host whose clock is wrong, a hand edit) would otherwise
look alive for ever: it is taken as stale. One that cannot be read as a lease is
nobody's (an engine writes it atomically, so a crash cannot leave it half written).
Either is said once, in one line naming the file, and the lease is taken over.
"""
from __future__ import annotations

import json
import logging
import os
import socket
from dataclasses import asdict, dataclass
from datetime import datetime

from engine.dockserver.base import STAGING, Dockserver
from engine.utc import parse_utc, utc_iso

log = logging.getLogger("genios.engine")

LEASE_FILE = "lease.json"
# Two hosts' clocks differ by a little: a heartbeat this far ahead is still taken at its word.
FUTURE_SLACK_S = 5.0


class LeaseConflict(Exception):
    """Another live engine holds the glider: one line saying which."""


@dataclass(frozen=True)
class LeaseRecord:
    engine_id: str      # the journal id of the holding engine's state folder
    host: str
    pid: int
    state_dir: str
    heartbeat: str      # UTC ISO time of the last refresh

    @classmethod
    def mine(cls, engine_id: str, state_dir, now: datetime) -> "LeaseRecord":
        return cls(engine_id, socket.gethostname(), os.getpid(), str(state_dir), utc_iso(now))


def read_lease(ds: Dockserver) -> LeaseRecord | None:
    """The lease on the dockserver; None when there is none or it is not one (see `_parse`)."""
    data = ds.read_staging(LEASE_FILE)
    return None if data is None else _parse(data)[0]


def _parse(data: bytes) -> tuple[LeaseRecord | None, str | None]:
    """(the lease, None), or (None, why it is not one)."""
    try:
        fields = json.loads(data.decode("utf-8"))
        lease = LeaseRecord(str(fields["engine_id"]), str(fields["host"]), int(fields["pid"]), str(fields["state_dir"]),
                      str(fields["heartbeat"]))
    except UnicodeDecodeError:
        return None, "not UTF-8 text"
    except (ValueError, RecursionError) as exc:
        return None, f"not JSON: {' '.join(str(exc).split())[:80]}"
    except KeyError as exc:
        return None, f"no {exc.args[0]} field"
    except (TypeError, OverflowError):
        return None, "not an object with engine_id, host, pid, state_dir and heartbeat"
    try:
        beat = parse_utc(lease.heartbeat)
    except ValueError:
        beat = None
    if beat is None or beat.tzinfo is None:
        return None, f"its heartbeat {lease.heartbeat[:40]!r} is not a UTC time"
    return lease, None


def lease_location(ds: Dockserver) -> str:
    staging = getattr(ds, "staging_location", None)     # a backend with no staging folder says where instead
    return f"{staging}{LEASE_FILE}" if staging else f"{ds.location}/{STAGING}/{LEASE_FILE}"


class Lease:
    """This engine's lease on one glider."""

    def __init__(self, engine_id: str, state_dir, ttl_s: float):
        self.engine_id = engine_id
        self.state_dir = state_dir
        self.ttl_s = ttl_s
        self._refreshed: datetime | None = None
        self._warned = None       # the problem (or future lease) last warned about: once, not every poll

    def hold(self, ds: Dockserver, now: datetime) -> None:
        """LeaseRecord or refresh; LeaseConflict when another live engine holds the glider."""
        data = ds.read_staging(LEASE_FILE)
        lease, problem = _parse(data) if data is not None else (None, None)
        if problem is not None:
            self._warn(problem, f"{ds.glider}: the lease {lease_location(ds)} cannot be read ({problem}): taking the "
                                "glider over")
        elif lease is not None and lease.engine_id != self.engine_id:
            age_s = (now - parse_utc(lease.heartbeat)).total_seconds()
            if age_s < -FUTURE_SLACK_S:
                self._warn(lease, f"{ds.glider}: the lease {lease_location(ds)} of host {lease.host} (pid "
                                  f"{lease.pid}) has its heartbeat {lease.heartbeat}, {-age_s:.0f} s in the future "
                                  "(a clock is wrong): taken as stale, taking the glider over")
            elif age_s <= self.ttl_s:
                self._refreshed = None
                raise LeaseConflict(
                    f"glider {ds.glider} is held on the dockserver by another GENIoS engine (host {lease.host}, pid "
                    f"{lease.pid}, state {lease.state_dir}, {max(age_s, 0):.0f} s ago): this one will not upload or "
                    "withdraw while it does; stop one of them")
        elif lease is not None and self._refreshed is not None \
                and (now - self._refreshed).total_seconds() < self.ttl_s / 3:
            return      # ours and fresh: no write this poll
        ds.write_staging(LEASE_FILE, json.dumps(asdict(LeaseRecord.mine(self.engine_id, self.state_dir, now))).encode())
        self._refreshed = now

    def _warn(self, what, line: str) -> None:
        if what != self._warned:
            self._warned = what
            log.warning("%s", line)

    def release(self, ds: Dockserver) -> None:
        """Give the glider up on a clean stop (only our own lease)."""
        lease = read_lease(ds)
        if lease is not None and lease.engine_id == self.engine_id:
            ds.remove_staging(LEASE_FILE)
        self._refreshed = None
