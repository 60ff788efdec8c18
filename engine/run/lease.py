"""One engine per glider on a dockserver: a claim kept beside the glider's to-glider folder.

The flock in the state folder (`engine.run.lock`) stops two engines sharing a state
folder; it cannot see an engine with another state folder, or on another computer,
pointed at the same dockserver. Such a pair would upload over each other and both
journals would say `verified`. So the engine that uploads claims the glider on the
dockserver side: `<glider>/.genios-staging/lease.json` names the engine (its
journal's id, host, pid, state folder) and is refreshed while it runs. An engine that
finds a live claim of another refuses to upload or withdraw and says who holds it;
a claim not refreshed for `ttl_s` is an engine that died, and may be taken over.

A claim is a file anyone can write, so it is doubted like any input. One whose
heartbeat is in the future (a host whose clock is wrong, a hand edit) would otherwise
look alive for ever: it is taken as stale. One that cannot be read as a claim is
nobody's (an engine writes it atomically, so a crash cannot leave it half written).
Either is said once, in one line naming the file, and the claim is taken over.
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


class ClaimConflict(Exception):
    """Another live engine holds the glider: one line saying which."""


@dataclass(frozen=True)
class Claim:
    engine_id: str      # the journal id of the claiming engine's state folder
    host: str
    pid: int
    state_dir: str
    heartbeat: str      # UTC ISO time of the last refresh

    @classmethod
    def mine(cls, engine_id: str, state_dir, now: datetime) -> "Claim":
        return cls(engine_id, socket.gethostname(), os.getpid(), str(state_dir), utc_iso(now))


def read_claim(ds: Dockserver) -> Claim | None:
    """The claim on the dockserver; None when there is none or it is not a claim (see `claim_problem`)."""
    data = ds.read_staging(LEASE_FILE)
    return None if data is None else _parse(data)[0]


def _parse(data: bytes) -> tuple[Claim | None, str | None]:
    """(the claim, None), or (None, why it is not one)."""
    try:
        fields = json.loads(data.decode("utf-8"))
        claim = Claim(str(fields["engine_id"]), str(fields["host"]), int(fields["pid"]), str(fields["state_dir"]),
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
        beat = parse_utc(claim.heartbeat)
    except ValueError:
        beat = None
    if beat is None or beat.tzinfo is None:
        return None, f"its heartbeat {claim.heartbeat[:40]!r} is not a UTC time"
    return claim, None


def lease_location(ds: Dockserver) -> str:
    return f"{ds.location}/{STAGING}/{LEASE_FILE}"


class Lease:
    """This engine's claim on one glider."""

    def __init__(self, engine_id: str, state_dir, ttl_s: float):
        self.engine_id = engine_id
        self.state_dir = state_dir
        self.ttl_s = ttl_s
        self._refreshed: datetime | None = None
        self._warned = None       # the problem (or future claim) last warned about: once, not every poll

    def hold(self, ds: Dockserver, now: datetime) -> None:
        """Claim or refresh; ClaimConflict when another live engine holds the glider."""
        data = ds.read_staging(LEASE_FILE)
        claim, problem = _parse(data) if data is not None else (None, None)
        if problem is not None:
            self._warn(problem, f"{ds.glider}: the claim {lease_location(ds)} cannot be read ({problem}): taking the "
                                "glider over")
        elif claim is not None and claim.engine_id != self.engine_id:
            age_s = (now - parse_utc(claim.heartbeat)).total_seconds()
            if age_s < -FUTURE_SLACK_S:
                self._warn(claim, f"{ds.glider}: the claim {lease_location(ds)} of host {claim.host} (pid "
                                  f"{claim.pid}) has its heartbeat {claim.heartbeat}, {-age_s:.0f} s in the future "
                                  "(a clock is wrong): taken as stale, taking the glider over")
            elif age_s <= self.ttl_s:
                self._refreshed = None
                raise ClaimConflict(
                    f"glider {ds.glider} is held on the dockserver by another GENIoS engine (host {claim.host}, pid "
                    f"{claim.pid}, state {claim.state_dir}, {max(age_s, 0):.0f} s ago): this one will not upload or "
                    "withdraw while it does; stop one of them")
        elif claim is not None and self._refreshed is not None \
                and (now - self._refreshed).total_seconds() < self.ttl_s / 3:
            return      # ours and fresh: no write this poll
        ds.write_staging(LEASE_FILE, json.dumps(asdict(Claim.mine(self.engine_id, self.state_dir, now))).encode())
        self._refreshed = now

    def _warn(self, what, line: str) -> None:
        if what != self._warned:
            self._warned = what
            log.warning("%s", line)

    def release(self, ds: Dockserver) -> None:
        """Give the glider up on a clean stop (only our own claim)."""
        claim = read_claim(ds)
        if claim is not None and claim.engine_id == self.engine_id:
            ds.remove_staging(LEASE_FILE)
        self._refreshed = None
