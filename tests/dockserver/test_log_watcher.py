"""LogWatcher on a real dockserver folder fed with the real unit_1033 dialog logs.

The logs are copied into a tmp dockserver tree piece by piece, the way the
dockserver writes them during a connection; the oracle is the dialog parser
reading the same bytes as whole files (`parse_log_bytes` / `parse_log_files`).
"""
from __future__ import annotations

import os
import shutil
import tempfile
from datetime import datetime, timedelta, timezone
from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

from engine.dockserver.base import DockserverError
from engine.dockserver.local import LocalDockserver
from engine.dockserver.watch import QUIET_BEFORE_FINISH, LogWatcher, WatchUpdate
from engine.slocum.dialog import same_fix
from tests.dockserver.arriving_logs import append, drain, expected, polls_as_they_arrive

GLIDER = "unit_1033"
FIRST = f"{GLIDER}_20250126T072155_network_net_0.log"    # 3 dialogs, one fix
SECOND = f"{GLIDER}_20250126T115841_network_net_0.log"   # 5 dialogs, another fix
RECONNECT = f"{GLIDER}_20250126T072655_network_net_0.log"


class Clock:
    def __init__(self) -> None:
        self.t = datetime(2025, 1, 26, 12, 30, tzinfo=timezone.utc)

    def __call__(self) -> datetime:
        return self.t

    def advance(self, delta: timedelta) -> None:
        self.t += delta


@pytest.fixture
def real(dialog_logs: Path) -> dict[str, bytes]:
    return {name: (dialog_logs / name).read_bytes() for name in (FIRST, SECOND)}


def make_tree(root: Path) -> LocalDockserver:
    return LocalDockserver(root, GLIDER, create=True)


def first_dialog_end(data: bytes) -> int:
    """Offset just past the CR ending the first line after the first dialog's sensor block."""
    line = data.index(b"No login script found")
    return data.index(b"\r", line) + 1


def fixes(surfacings) -> list[tuple]:
    return [(s.fix_time, s.lat, s.lon) for s in surfacings]


# ------------------------------------------------------------------ growing logs

def test_a_growing_log_is_read_once_and_the_fix_found_as_its_first_dialog_ends(tmp_path, real):
    data = real[FIRST]
    ds, clock = make_tree(tmp_path), Clock()
    watcher = LogWatcher(ds, now=clock)
    end = first_dialog_end(data)
    assert data[end : end + 1] == b"\n"
    crlf = data.index(b"\r\n", 100) + 1                     # between a CR and its LF
    mid_line = data.index(b"GPS Location:") + 20            # inside the fix line
    cuts = sorted({mid_line, crlf, end - 1, end, *range(3000, len(data), 1709), len(data)})
    seen, bytes_read, start = {}, 0, 0
    for cut in cuts:
        append(ds, FIRST, data[start:cut])
        update = watcher.poll()
        bytes_read += update.bytes_read
        for s in update.surfacings:
            seen.setdefault(cut, []).append(s)
        start = cut
    assert bytes_read == len(data)                          # nothing read twice
    assert min(seen) == end, "reported on the poll that completed the first dialog, not before"
    first = seen[end][0]
    assert first.dialogs == 1 and first.log_file == FIRST
    final = expected({FIRST: data}).surfacings
    assert len(final) == 1
    # Every later report is the same fix, only with more dialogs merged in.
    reports = [s for cut in sorted(seen) for s in seen[cut]]
    assert {(s.fix_time, s.lat, s.lon) for s in reports} == {(final[0].fix_time, final[0].lat, final[0].lon)}
    assert [s.dialogs for s in reports] == sorted(s.dialogs for s in reports)
    assert reports[-1] == final[0]
    assert watcher.file_states() == {FIRST: (ds.list_logs()[0].identity, len(data), ds.list_logs()[0].mtime)}


def test_events_and_warnings_match_the_whole_file_parse(tmp_path, real):
    data = real[FIRST]
    ds, clock = make_tree(tmp_path), Clock()
    watcher = LogWatcher(ds, now=clock)
    got = WatchUpdate()
    for start in range(0, len(data), 333):
        append(ds, FIRST, data[start : start + 333])
        u = watcher.poll()
        got.files_sent += u.files_sent
        got.warnings += u.warnings
    u = drain(watcher, clock)
    whole = expected({FIRST: data})
    assert got.files_sent == whole.files_sent and len(whole.files_sent) == 4
    assert got.warnings == whole.warnings


def test_a_short_surfacing_with_a_single_dialog(tmp_path, real):
    data = real[FIRST]
    end = first_dialog_end(data)
    short = data[:end] + b"\nConnection Event: Carrier Detect lost.\r\n"
    ds = make_tree(tmp_path)
    append(ds, FIRST, short)
    got = LogWatcher(ds, now=Clock()).poll().surfacings
    assert got == expected({FIRST: short}).surfacings
    assert [s.dialogs for s in got] == [1]


def test_a_dialog_cut_at_the_end_of_the_file_counts_once_the_log_is_closed(tmp_path, real):
    data = real[FIRST]
    cut = data[: data.index(b"m_water_vy")]       # the link dropped inside the sensor block
    ds, clock = make_tree(tmp_path), Clock()
    append(ds, FIRST, cut)
    watcher = LogWatcher(ds, now=clock)
    assert watcher.poll().surfacings == []         # the connection may still be going
    clock.advance(QUIET_BEFORE_FINISH)
    got = watcher.poll().surfacings
    assert fixes(got) == fixes(expected({FIRST: cut}).surfacings) and len(got) == 1
    assert got[0].sensor_value("m_water_vx") == pytest.approx(-0.009871313501054)


def test_an_older_log_is_finished_when_the_glider_calls_again(tmp_path, real):
    data = real[FIRST]
    cut = data[: data.index(b"m_water_vy")]
    ds = make_tree(tmp_path)
    append(ds, FIRST, cut)
    watcher = LogWatcher(ds, now=Clock())
    assert watcher.poll().surfacings == []
    append(ds, SECOND, real[SECOND])
    got = watcher.poll().surfacings
    assert fixes(got) == fixes(expected({FIRST: cut, SECOND: real[SECOND]}).surfacings)
    assert len(got) == 2


# ------------------------------------------------------------------ reconnects and restarts

def reconnect_pair(data: bytes) -> tuple[bytes, bytes]:
    """The first log cut where its second dialog starts, as two connections."""
    at = data.index(b"Glider unit_1033 at surface.")
    before = data[:at] + b"Connection Event: Carrier Detect lost.\r\n"
    after = b"Connection Event: Carrier Detect found.264000    Iridium console active and ready...\r\n" + data[at:]
    return before, after


def test_one_surfacing_spread_over_two_log_files_is_one_surfacing(tmp_path, real):
    before, after = reconnect_pair(real[FIRST])
    ds, clock = make_tree(tmp_path), Clock()
    watcher = LogWatcher(ds, now=clock)
    append(ds, FIRST, before)
    one = watcher.poll().surfacings
    assert [s.dialogs for s in one] == [1]
    append(ds, RECONNECT, after)
    two = watcher.poll().surfacings
    assert len(two) == 1 and same_fix(one[0], two[0])
    assert (two[0].fix_time, two[0].log_file, two[0].line) == (one[0].fix_time, FIRST, one[0].line)
    assert two[0].dialogs == 3
    assert drain(watcher, clock).surfacings == []
    assert [two[0]] == expected({FIRST: before, RECONNECT: after}).surfacings


def test_after_a_restart_the_same_surfacing_comes_out_identical(tmp_path, real):
    before, after = reconnect_pair(real[FIRST])
    ds = make_tree(tmp_path)
    append(ds, FIRST, before)
    append(ds, RECONNECT, after[:5000])
    first_run = LogWatcher(ds, now=Clock())
    seen = first_run.poll().surfacings
    append(ds, RECONNECT, after[5000:])
    seen += first_run.poll().surfacings
    again = LogWatcher(ds, now=Clock()).poll().surfacings   # a fresh engine reads it all
    assert fixes(again) == fixes(seen[-1:]) and again[-1] == seen[-1]


def test_logs_written_while_no_one_watched_are_all_found_on_the_first_poll(tmp_path, real):
    before, after = reconnect_pair(real[FIRST])
    ds = make_tree(tmp_path)
    files = {FIRST: before, RECONNECT: after, SECOND: real[SECOND]}
    for name, data in files.items():
        append(ds, name, data)
    watcher = LogWatcher(ds, now=Clock())
    update = watcher.poll()
    assert update.surfacings == expected(files).surfacings
    assert len(update.surfacings) == 2
    assert update.bytes_read == sum(map(len, files.values()))
    assert watcher.poll().bytes_read == 0


def test_skip_keeps_logs_the_caller_already_has_from_being_read_again(tmp_path, real):
    ds, clock = make_tree(tmp_path), Clock()
    append(ds, FIRST, real[FIRST])
    first_run = LogWatcher(ds, now=clock)
    first_run.poll()
    journal = first_run.file_states()          # what the engine persisted before it stopped

    def already_read(f):
        return journal.get(f.name) == (f.identity, f.size, f.mtime)

    append(ds, SECOND, real[SECOND])           # the glider surfaced while the engine was down
    watcher = LogWatcher(ds, skip=already_read, now=clock)
    update = watcher.poll()
    assert update.bytes_read == len(real[SECOND])
    assert fixes(update.surfacings) == fixes(expected({SECOND: real[SECOND]}).surfacings)
    assert watcher.file_states()[FIRST] == journal[FIRST]


def test_a_skipped_log_that_grows_reports_only_what_is_new(tmp_path, real):
    data = real[FIRST]
    half = data.index(b"zModem transfer DONE for file 01030032.scd")
    ds, clock = make_tree(tmp_path), Clock()
    append(ds, FIRST, data[:half])
    first_run = LogWatcher(ds, now=clock)
    before = first_run.poll()
    journal = first_run.file_states()
    watcher = LogWatcher(ds, skip=lambda f: journal.get(f.name) == (f.identity, f.size, f.mtime), now=clock)
    assert watcher.poll().bytes_read == 0
    append(ds, FIRST, data[half:])
    update = watcher.poll()
    whole = expected({FIRST: data})
    assert [f.name for f in before.files_sent + update.files_sent] == [f.name for f in whole.files_sent]
    assert [f.name for f in update.files_sent] == ["01030032.scd"]
    assert fixes(update.surfacings) == fixes(whole.surfacings)   # the caller dedupes it


# ------------------------------------------------------------------ files that change under us

def test_a_log_that_shrinks_is_read_again_with_a_warning(tmp_path, real):
    data = real[FIRST]
    ds = make_tree(tmp_path)
    append(ds, FIRST, data)
    watcher = LogWatcher(ds, now=Clock())
    first = watcher.poll().surfacings
    short = data[: first_dialog_end(data) + 1]
    (ds.glider_dir / "logs" / FIRST).write_bytes(short)       # truncated in place
    update = watcher.poll()
    assert [w.message for w in update.warnings] == [f"log {FIRST} shrank; reading it again from the start"]
    assert str(update.warnings[0]).startswith(FIRST)
    assert update.bytes_read == len(short)
    assert fixes(update.surfacings) == fixes(first)
    assert update.surfacings[0].dialogs == 1


def test_a_log_that_is_replaced_is_read_again_with_a_warning(tmp_path, real):
    ds = make_tree(tmp_path)
    logs = ds.glider_dir / "logs"
    append(ds, FIRST, real[FIRST])
    watcher = LogWatcher(ds, now=Clock())
    watcher.poll()
    (logs / "new.tmp").write_bytes(real[FIRST] + real[SECOND])
    os.replace(logs / "new.tmp", logs / FIRST)                # another file, another inode
    update = watcher.poll()
    assert [w.message for w in update.warnings] == [f"log {FIRST} was replaced; reading it again from the start"]
    assert update.bytes_read == len(real[FIRST]) + len(real[SECOND])
    old_fix, new_fix = expected({FIRST: real[FIRST] + real[SECOND]}).surfacings
    # The fix read before is found again unchanged, so only the new one is news.
    assert fixes(update.surfacings) == fixes([new_fix])
    assert update.surfacings[0].log_file == FIRST


def polled_then_touched(tmp_path: Path, data: bytes, mtime_by_s: int):
    """FIRST holding `data`, polled once, then only its time moved by `mtime_by_s`: the next poll's update."""
    ds = make_tree(tmp_path)
    path = ds.glider_dir / "logs" / FIRST
    append(ds, FIRST, data)
    watcher = LogWatcher(ds, now=Clock())
    watcher.poll()
    st = os.stat(path)
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns + mtime_by_s * 1_000_000_000))
    return watcher.poll()


def test_a_log_rewritten_with_an_older_time_is_read_again(tmp_path, real):
    update = polled_then_touched(tmp_path, real[FIRST], -60)
    assert [w.message for w in update.warnings] == [f"log {FIRST} was replaced; reading it again from the start"]
    assert update.bytes_read == len(real[FIRST])


def test_a_garbled_line_only_yields_a_warning(tmp_path, real):
    data = real[FIRST]
    at = data.index(b"Glider unit_1033 at surface.")
    garbled = data[:at] + b"GPS Location:  6199.509 N   228.1\x7f\xff7 E measured  61.302 secs ago\r\n" + data[at:]
    ds = make_tree(tmp_path)
    append(ds, FIRST, garbled[:at + 30])
    watcher = LogWatcher(ds, now=Clock())
    got = watcher.poll()
    append(ds, FIRST, garbled[at + 30:])
    got2 = watcher.poll()
    whole = expected({FIRST: garbled})
    assert got.warnings + got2.warnings == whole.warnings and len(whole.warnings) >= 1
    assert fixes(got2.surfacings) == fixes(expected({FIRST: data}).surfacings)


def test_a_log_that_vanishes_between_listing_and_reading_is_skipped(tmp_path, real):
    class RemovesAfterListing(LocalDockserver):
        """The dockserver moves a log away right after we listed it."""

        def list_logs(self):
            listed = super().list_logs()
            (self.glider_dir / "logs" / FIRST).unlink(missing_ok=True)
            return listed

    make_tree(tmp_path)
    ds = RemovesAfterListing(tmp_path, GLIDER)
    append(ds, FIRST, real[FIRST])
    append(ds, SECOND, real[SECOND])
    update = LogWatcher(ds, now=Clock()).poll()
    assert [w.message for w in update.warnings] == [f"log {FIRST} vanished before it could be read; skipped"]
    assert fixes(update.surfacings) == fixes(expected({SECOND: real[SECOND]}).surfacings)


def test_a_dockserver_failing_mid_poll_loses_nothing(tmp_path, real):
    class DropsTheLink(LocalDockserver):
        broken = True

        def read_log(self, name, offset):
            if name == SECOND and self.broken:
                raise DockserverError(f"connection to {self.location} lost while reading {name}")
            return super().read_log(name, offset)

    make_tree(tmp_path)
    ds = DropsTheLink(tmp_path, GLIDER)
    append(ds, FIRST, real[FIRST])
    append(ds, SECOND, real[SECOND])
    watcher = LogWatcher(ds, now=Clock())
    with pytest.raises(DockserverError, match="connection to"):
        watcher.poll()
    ds.broken = False
    update = watcher.poll()
    assert update.surfacings == expected(real).surfacings and len(update.surfacings) == 2
    assert update.bytes_read == len(real[FIRST]) + len(real[SECOND])


NOBODY = 65534


def as_a_pilot_account(body, tree: Path) -> None:
    """Run body() as an unprivileged user: root (as in CI) reads files whatever their mode.

    Not root already: body() here. Root: `tree` is handed to nobody (65534) and body()
    runs in a forked child that has dropped to nobody; its assertion error fails the test.
    """
    if os.geteuid() != 0:
        body()
        return
    # nobody cannot read root's Python installation: what body() imports lazily, import now
    import _strptime  # noqa: F401  (datetime.strptime's)
    for folder, dirs, files in os.walk(tree):
        for name in (folder, *(os.path.join(folder, n) for n in dirs + files)):
            os.chown(name, NOBODY, NOBODY)
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:   # the child: never back into pytest
        os.close(read)
        message = b""
        try:
            os.setgid(NOBODY)
            os.setuid(NOBODY)
            body()
        except BaseException as e:   # noqa: BLE001 - reported to the parent
            message = f"{type(e).__name__}: {e}".encode()
        os.write(write, message)
        os._exit(0)
    os.close(write)
    with os.fdopen(read, "rb") as pipe:
        message = pipe.read().decode()
    _, status = os.waitpid(pid, 0)
    assert message == "" and os.waitstatus_to_exitcode(status) == 0, f"as user nobody: {message or status}"


def test_an_unreadable_log_is_a_warning_once_then_read_when_it_can_be(real):
    tree = Path(tempfile.mkdtemp(prefix="genios-unreadable-", dir="/tmp"))   # where nobody can reach it
    tree.chmod(0o755)
    try:
        ds = make_tree(tree)
        append(ds, FIRST, real[FIRST])
        path = ds.glider_dir / "logs" / FIRST

        def body():
            path.chmod(0)
            watcher = LogWatcher(ds, now=Clock())
            first = watcher.poll()
            assert len(first.warnings) == 1 and str(path) in first.warnings[0].message
            assert watcher.poll().warnings == []
            path.chmod(0o644)
            assert len(watcher.poll().surfacings) == 1

        as_a_pilot_account(body, tree)
    finally:
        shutil.rmtree(tree, ignore_errors=True)


def test_a_missing_logs_folder_is_one_line_naming_it(tmp_path):
    ds = make_tree(tmp_path)
    (ds.glider_dir / "logs").rmdir()
    with pytest.raises(DockserverError) as err:
        LogWatcher(ds).poll()
    assert str(err.value) == f"dockserver folder {ds.glider_dir / 'logs'} is missing"


# ------------------------------------------------------------------ any way of cutting the logs

@settings(max_examples=25, deadline=None)
@given(cuts=st.lists(st.integers(min_value=1, max_value=20_000), max_size=12))
def test_however_the_logs_arrive_the_result_is_the_whole_file_parse(dialog_logs, cuts):
    data = {name: (dialog_logs / name).read_bytes() for name in (FIRST, SECOND)}
    with tempfile.TemporaryDirectory() as tmp:
        ds, clock = make_tree(Path(tmp)), Clock()
        watcher = LogWatcher(ds, now=clock)
        reports, sent, bytes_read = [], [], 0
        for u in polls_as_they_arrive(ds, watcher, data, cuts):
            reports += u.surfacings
            sent += u.files_sent
            bytes_read += u.bytes_read
        u = drain(watcher, clock)
        reports += u.surfacings
        oracle = expected(data)
        assert bytes_read == sum(map(len, data.values()))
        latest = {}
        for s in reports:
            latest[(s.fix_time, s.lat, s.lon)] = s
        assert list(latest.values()) == oracle.surfacings
        assert sent == oracle.files_sent


@pytest.mark.parametrize("how", ["same size, another fix", "truncated and grown past its old size"])
def test_a_log_rewritten_in_place_is_read_again(tmp_path, real, how):
    # copytruncate or a re-sent file: the same inode, the same size or more, other bytes.
    data = real[FIRST]
    if how == "same size, another fix":
        rewritten = data.replace(b"6127.509 N", b"6127.519 N")      # byte for byte as long
        assert len(rewritten) == len(data)
        lat = 61 + 27.519 / 60
    else:
        rewritten = real[SECOND] + b"surface_4: Waiting for final GPS fix.\r\n" * 40
        assert len(rewritten) > len(data)
        lat = 61 + 24.806 / 60
    ds = make_tree(tmp_path)
    path = ds.glider_dir / "logs" / FIRST
    append(ds, FIRST, data)
    watcher = LogWatcher(ds, now=Clock())
    [before] = watcher.poll().surfacings
    st = os.stat(path)
    with open(path, "r+b") as f:                                 # rewritten in place
        f.truncate(0)
        f.write(rewritten)
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000_000))
    assert os.stat(path).st_ino == st.st_ino
    update = watcher.poll()
    assert [w.message for w in update.warnings] == [f"log {FIRST} was rewritten in place; reading it again from the start"]
    assert [s.lat for s in update.surfacings] == [pytest.approx(lat)]
    assert before.lat == pytest.approx(61 + 27.509 / 60)


def test_a_log_only_touched_is_not_read_again(tmp_path, real):
    update = polled_then_touched(tmp_path, real[FIRST], +1)
    assert update.warnings == [] and update.surfacings == [] and update.bytes_read == 0
