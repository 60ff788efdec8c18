"""Snapshot: a stamp vouches for what was read only once its whole second is surely over."""
from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from engine.dockserver.listing import SETTLE_S, Snapshot, log_order


def test_a_read_in_the_second_of_a_change_is_not_trusted_until_read_again_later():
    snap = Snapshot()
    assert not snap.vouches((100, 4096), now=10.0)      # first seen: read it
    snap.store(["a.log"], read_at=10.0)
    assert not snap.vouches((100, 4096), now=10.5)      # same second, maybe changed since the read: again
    snap.store(["a.log", "b.log"], read_at=10.5)
    assert not snap.vouches((100, 4096), now=11.0)
    snap.store(["a.log", "b.log"], read_at=11.0 + SETTLE_S)
    assert snap.vouches((100, 4096), now=12.5)          # read after the second was over: good for ever
    assert snap.value == ["a.log", "b.log"]
    assert not snap.vouches((101, 4096), now=13.0)      # changed: nothing vouched for
    assert snap.value is None


@given(reads=st.lists(st.floats(0, 5), min_size=1, max_size=6))
def test_nothing_read_within_settle_of_the_first_sight_is_vouched_for(reads):
    snap = Snapshot()
    snap.vouches((7, 1), now=0.0)
    for t in sorted(reads):
        snap.store("x", read_at=t)
    assert snap.vouches((7, 1), now=10.0) == (max(reads) >= SETTLE_S)


def test_logs_are_ordered_by_their_connection_start_then_name():
    names = ["unit_1033_20250126T115841_network_net_0.log", "notes.log", "unit_1033_20250126T072155_network_net_0.log"]
    assert sorted(names, key=log_order)[-1] == "notes.log"    # no stamp: after the stamped ones
    assert sorted(names, key=log_order)[0] == "unit_1033_20250126T072155_network_net_0.log"
