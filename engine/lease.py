"""One engine per glider on a dockserver: a claim kept beside the glider's to-glider folder.

The flock in the state folder (`engine.lock`) stops two engines sharing a state
folder; it cannot see an engine with another state folder, or on another computer,
pointed at the same dockserver. Such a pair would upload over each other and both
journals would say `verified`. So the engine that uploads claims the glider on the
dockserver side: `<glider>/.genios-staging/lease.json` names the engine (its
journal's id, host, pid, state folder) and is refreshed while it runs. An engine that
finds a live claim of another refuses to upload or withdraw and says who holds it;
a claim not refreshed for `ttl_s` is an engine that died, and may be taken over.
"""
from __future__ import annotations

import json
import os
import socket
from dataclasses import asdict, dataclass
from datetime import datetime

from engine.dockserver.base import Dockserver
from engine.utc import parse_utc, utc_iso

LEASE_FILE = "lease.json"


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
    data = ds.read_staging(LEASE_FILE)
    if data is None:
        return None
    try:
        fields = json.loads(data.decode("utf-8"))
        return Claim(str(fields["engine_id"]), str(fields["host"]), int(fields["pid"]), str(fields["state_dir"]),
                     str(fields["heartbeat"]))
    except (ValueError, KeyError, TypeError):
        return None     # unreadable: nobody's claim (a crash mid-write cannot leave one: writes are atomic)


class Lease:
    """This engine's claim on one glider."""

    def __init__(self, engine_id: str, state_dir, ttl_s: float):
        self.engine_id = engine_id
        self.state_dir = state_dir
        self.ttl_s = ttl_s
        self._refreshed: datetime | None = None

    def hold(self, ds: Dockserver, now: datetime) -> None:
        """Claim or refresh; ClaimConflict when another live engine holds the glider."""
        claim = read_claim(ds)
        if claim is not None and claim.engine_id != self.engine_id:
            age_s = (now - parse_utc(claim.heartbeat)).total_seconds()
            if age_s <= self.ttl_s:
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

    def release(self, ds: Dockserver) -> None:
        """Give the glider up on a clean stop (only our own claim)."""
        claim = read_claim(ds)
        if claim is not None and claim.engine_id == self.engine_id:
            ds.remove_staging(LEASE_FILE)
        self._refreshed = None
