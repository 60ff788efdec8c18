"""LocalDockserver on real folders: listing, incremental reads, safe uploads, archive."""
from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import stat
import textwrap
import threading
from datetime import datetime, timezone
from pathlib import Path

import pytest

from engine.dockserver.base import Dockserver, DockserverError, parse_archive_name, RemoteFileError, RemoteFileMissing
from engine.dockserver.local import LocalDockserver
from tests.folder_events import FolderEvents

GLIDER = "unit_1033"
GOTO = "goto_l10.ma"
OLD_GOTO = b"behavior_name=goto_list\n# old plan\n<start:b_arg>\nb_arg: num_waypoints(nodim) 1\n<end:b_arg>\n<start:waypoints>\n-8008.000 3124.000\n<end:waypoints>\n"
NEW_GOTO = OLD_GOTO.replace(b"old plan", b"new plan").replace(b"-8008.000", b"-8010.500")


@pytest.fixture
def ds(tmp_path: Path) -> LocalDockserver:
    return LocalDockserver(tmp_path / "gliders", GLIDER, create=True)


def folder(ds: LocalDockserver, name: str) -> Path:
    return ds.glider_dir / name


def test_is_a_dockserver(ds):
    assert isinstance(ds, Dockserver)
    assert ds.glider == GLIDER
    assert all(folder(ds, f).is_dir() for f in ("logs", "to-glider", "from-glider", "archive"))


def test_lists_logs_by_name_and_reads_from_an_offset(ds):
    logs = folder(ds, "logs")
    (logs / f"{GLIDER}_20250126T115841_network_net_0.log").write_bytes(b"second connection\r\n")
    (logs / f"{GLIDER}_20250126T072155_network_net_0.log").write_bytes(b"Vehicle Name: unit_1033\r\n")
    (logs / "notes.txt").write_text("not a log")
    (logs / "folder.log").mkdir()
    listed = ds.list_logs()
    assert [f.name for f in listed] == [
        f"{GLIDER}_20250126T072155_network_net_0.log",
        f"{GLIDER}_20250126T115841_network_net_0.log",
    ]
    first = listed[0]
    assert first.size == len(b"Vehicle Name: unit_1033\r\n")
    assert ds.read_log(first.name, 0) == b"Vehicle Name: unit_1033\r\n"
    assert ds.read_log(first.name, 14) == b"unit_1033\r\n"
    assert ds.read_log(first.name, first.size) == b""
    assert ds.read_log(first.name, first.size + 100) == b""

    with open(logs / first.name, "ab") as f:
        f.write(b"Curr Time: Sun Jan 26 07:21:40 2025 MT:  263958\r\n")
    grown = ds.list_logs()[0]
    assert grown.identity == first.identity and grown.size > first.size
    assert ds.read_log(first.name, first.size) == b"Curr Time: Sun Jan 26 07:21:40 2025 MT:  263958\r\n"

    replacement = logs / "replacement.tmp"
    replacement.write_bytes(b"other")
    os.replace(replacement, logs / first.name)
    assert ds.list_logs()[0].identity != first.identity


def test_a_log_that_vanished_is_named_in_the_error(ds):
    with pytest.raises(RemoteFileMissing) as err:
        ds.read_log("unit_1033_gone.log", 0)
    assert str(folder(ds, "logs") / "unit_1033_gone.log") in str(err.value)
    assert "\n" not in str(err.value)


def test_upload_lands_in_to_glider_with_its_digest(ds):
    events = FolderEvents(folder(ds, "to-glider"))
    digest = ds.upload_to_glider(GOTO, NEW_GOTO)
    assert digest == hashlib.sha256(NEW_GOTO).hexdigest()
    assert (folder(ds, "to-glider") / GOTO).read_bytes() == NEW_GOTO
    assert ds.read_to_glider(GOTO) == NEW_GOTO
    # Nothing was ever written inside to-glider: the finished file was renamed in.
    assert events.names() == [("moved in", GOTO)]
    assert sorted(os.listdir(folder(ds, "to-glider"))) == [GOTO]


def test_staging_is_a_sibling_of_to_glider_on_the_same_filesystem(ds):
    ds.upload_to_glider(GOTO, NEW_GOTO)
    to_glider = folder(ds, "to-glider")
    assert ds.staging_dir.parent == to_glider.parent
    assert to_glider not in ds.staging_dir.parents and ds.staging_dir != to_glider
    assert os.stat(ds.staging_dir).st_dev == os.stat(to_glider).st_dev
    assert list(ds.staging_dir.iterdir()) == []   # no leftovers


def test_upload_replaces_an_existing_goto_atomically(ds):
    final = folder(ds, "to-glider") / GOTO
    final.write_bytes(OLD_GOTO)
    with open(final, "rb") as reader_of_old:   # e.g. the dockserver starting to send it
        events = FolderEvents(folder(ds, "to-glider"))
        ds.upload_to_glider(GOTO, NEW_GOTO)
        assert reader_of_old.read() == OLD_GOTO   # the old file was never written over
    assert final.read_bytes() == NEW_GOTO
    assert events.names() == [("moved in", GOTO)]


def test_staging_that_cannot_start_leaves_the_old_goto_intact(ds):
    final = folder(ds, "to-glider") / GOTO
    final.write_bytes(OLD_GOTO)
    ds.staging_dir.write_text("a file where the staging folder should be")
    with pytest.raises(RemoteFileError) as err:
        ds.upload_to_glider(GOTO, NEW_GOTO)
    assert str(ds.staging_dir) in str(err.value) and "\n" not in str(err.value)
    assert os.listdir(folder(ds, "to-glider")) == [GOTO]
    assert final.read_bytes() == OLD_GOTO


def test_a_write_failing_midway_leaves_the_old_goto_intact(ds):
    """A file-size limit makes the staging write fail part way (like a full disk)."""
    final = folder(ds, "to-glider") / GOTO
    final.write_bytes(OLD_GOTO)
    script = textwrap.dedent(
        f"""
        import resource, signal
        from engine.dockserver.local import LocalDockserver
        from engine.dockserver.base import RemoteFileError
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        ds = LocalDockserver({str(ds.root)!r}, {GLIDER!r})
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, resource.RLIM_INFINITY))
        try:
            ds.upload_to_glider({GOTO!r}, b"x" * 100_000)
        except RemoteFileError as exc:
            print(exc)
        else:
            print("uploaded")
        """
    )
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert "cannot stage goto_l10.ma" in out.stdout and "to-glider left unchanged" in out.stdout
    assert os.listdir(folder(ds, "to-glider")) == [GOTO]
    assert final.read_bytes() == OLD_GOTO
    assert list(ds.staging_dir.iterdir()) == []


def test_a_failed_rename_leaves_nothing_staged(ds):
    (folder(ds, "to-glider") / GOTO).mkdir()   # something in the way that rename cannot replace
    with pytest.raises(RemoteFileError) as err:
        ds.upload_to_glider(GOTO, NEW_GOTO)
    assert "to-glider" in str(err.value)
    assert list(ds.staging_dir.iterdir()) == []


def test_stale_staging_files_from_a_killed_upload_are_cleared(ds):
    ds.staging_dir.mkdir()
    (ds.staging_dir / f"{GOTO}.999.deadbeef.tmp").write_bytes(NEW_GOTO[:10])
    ds.upload_to_glider(GOTO, NEW_GOTO)
    assert list(ds.staging_dir.iterdir()) == []


def test_withdraw_removes_only_the_superseded_plan(ds):
    ds.upload_to_glider(GOTO, OLD_GOTO)
    ds.upload_to_glider("yo10.ma", b"behavior_name=yo\n")
    assert ds.withdraw_from_to_glider(GOTO) is True
    assert ds.read_to_glider(GOTO) is None
    assert ds.read_to_glider("yo10.ma") == b"behavior_name=yo\n"
    assert ds.withdraw_from_to_glider(GOTO) is False


def test_archive_lists_sent_files_with_their_send_time(ds):
    archive = folder(ds, "archive")
    (archive / "20250126T115901_goto_l10.ma").write_bytes(NEW_GOTO)
    (archive / "20250126T072301_goto_l10.ma").write_bytes(OLD_GOTO)
    listed = ds.list_archive()
    assert [f.name for f in listed] == ["20250126T072301_goto_l10.ma", "20250126T115901_goto_l10.ma"]
    assert [f.size for f in listed] == [len(OLD_GOTO), len(NEW_GOTO)]
    assert parse_archive_name(listed[1].name) == (datetime(2025, 1, 26, 11, 59, 1, tzinfo=timezone.utc), GOTO)
    assert parse_archive_name("goto_l10.ma") is None
    assert parse_archive_name("20251399T000000_goto_l10.ma") is None
    assert ds.read_archive(listed[1].name) == NEW_GOTO
    with pytest.raises(RemoteFileMissing, match="20250101T000000_x.ma"):
        ds.read_archive("20250101T000000_x.ma")


def test_names_that_leave_the_folder_are_refused(ds):
    for bad in ("../logs/x.log", "..", "sub/goto_l10.ma", ""):
        with pytest.raises(DockserverError, match="plain file name"):
            ds.upload_to_glider(bad, b"x")
    with pytest.raises(DockserverError, match="plain file name"):
        ds.read_log("../to-glider/goto_l10.ma", 0)


@pytest.mark.parametrize("missing", ["logs", "to-glider", "from-glider", "archive"])
def test_a_missing_folder_is_named(tmp_path, missing):
    LocalDockserver(tmp_path, GLIDER, create=True)
    (tmp_path / GLIDER / missing).rmdir()
    with pytest.raises(DockserverError) as err:
        LocalDockserver(tmp_path, GLIDER)
    assert str(err.value) == f"dockserver folder {tmp_path / GLIDER / missing} is missing"


def test_a_missing_root_or_glider_is_named(tmp_path):
    with pytest.raises(DockserverError, match=str(tmp_path / "nowhere")):
        LocalDockserver(tmp_path / "nowhere", GLIDER)
    with pytest.raises(DockserverError, match=str(tmp_path / GLIDER)):
        LocalDockserver(tmp_path, GLIDER)


def test_a_logs_folder_removed_later_is_named(ds):
    folder(ds, "logs").rmdir()
    with pytest.raises(DockserverError, match=f"{folder(ds, 'logs')} is missing"):
        ds.list_logs()


# ---------------------------------------------------------------------------- files that are not files


def in_a_thread(fn, fifo: Path | None = None, wait_s: float = 30.0):
    """fn()'s result or exception, from a thread; fails (and frees it) if it is still blocked after wait_s."""
    out: dict = {}

    def run():
        try:
            out["value"] = fn()
        except BaseException as exc:  # noqa: BLE001 - handed to the test
            out["error"] = exc

    t = threading.Thread(target=run, daemon=True)
    t.start()
    t.join(wait_s)
    if t.is_alive() and fifo is not None:
        os.close(os.open(fifo, os.O_WRONLY | os.O_NONBLOCK))    # a writer comes and goes: the reader is freed
        t.join(wait_s)
    assert "value" in out or "error" in out, f"{fn} was still blocked after {wait_s:g} s"
    if "error" in out:
        raise out["error"]
    return out["value"]


def test_a_named_pipe_in_to_glider_is_refused_in_one_line_not_waited_on(ds):
    fifo = folder(ds, "to-glider") / GOTO
    os.mkfifo(fifo)
    with pytest.raises(RemoteFileError) as err:
        in_a_thread(lambda: ds.read_to_glider(GOTO), fifo)
    assert str(err.value) == f"cannot read queued file {fifo}: is a named pipe, not a regular file"
    with pytest.raises(RemoteFileError, match="is a named pipe, not a regular file: refusing to replace it"):
        ds.upload_to_glider(GOTO, NEW_GOTO)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)          # someone's setup, left as it was
    assert not list(ds.staging_dir.glob("*.tmp"))


MEMORY_CAP = """
import resource, sys
resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))   # an unbounded read dies here, not the machine
from engine.dockserver.local import LocalDockserver
from engine.dockserver.base import RemoteFileError
try:
    print(len(LocalDockserver(sys.argv[1], sys.argv[2]).read_to_glider(sys.argv[3])))
except RemoteFileError as exc:
    print(exc)
"""


def test_a_link_to_dev_zero_or_out_of_the_folder_is_never_read(ds, tmp_path):
    goto = folder(ds, "to-glider") / GOTO
    goto.symlink_to("/dev/zero")
    done = subprocess.run([sys.executable, "-c", MEMORY_CAP, str(ds.root), GLIDER, GOTO], capture_output=True,
                          text=True, timeout=120, cwd=Path(__file__).resolve().parents[2])
    assert done.stdout == f"cannot read queued file {goto}: is a link to /dev/zero, outside {ds.glider_dir}: " \
                          "not read\n", done.stderr[-500:]
    outside = tmp_path / "elsewhere.txt"
    outside.write_bytes(OLD_GOTO)
    lease = ds.staging_dir / "lease.json"
    ds.staging_dir.mkdir()
    lease.symlink_to(outside)
    with pytest.raises(RemoteFileError, match=f"is a link to {outside}, outside"):
        ds.read_staging("lease.json")
    log = folder(ds, "logs") / f"{GLIDER}_20250126T072155_network_net_0.log"
    log.symlink_to(outside)
    with pytest.raises(RemoteFileError, match="outside"):
        ds.read_log(log.name, 0)
    # A link that stays in the glider's folder is the dockserver's own business: it is read.
    goto.unlink()
    (folder(ds, "archive") / f"20250126T072301_{GOTO}").write_bytes(OLD_GOTO)
    goto.symlink_to(Path("..") / "archive" / f"20250126T072301_{GOTO}")
    assert ds.read_to_glider(GOTO) == OLD_GOTO


def test_a_goto_file_far_too_big_is_refused_in_one_line(ds):
    goto = folder(ds, "to-glider") / GOTO
    with open(goto, "wb") as f:
        f.truncate(100_000_000)             # 100 MB, sparse: no disk used, and never in memory
    with pytest.raises(RemoteFileError) as err:
        ds.read_to_glider(GOTO)
    assert str(err.value) == (f"cannot read queued file {goto}: is 100 MB, larger than such a file can be "
                              f"(at most 16 KB): not read")


def test_a_huge_log_is_read_a_bounded_piece_per_poll(ds):
    log = folder(ds, "logs") / f"{GLIDER}_20250126T072155_network_net_0.log"
    with open(log, "wb") as f:
        f.truncate(64 << 20)                # 64 MB, sparse
    got, offset = [], 0
    while offset < 64 << 20:
        piece = ds.read_log(log.name, offset)
        assert 0 < len(piece) <= 8 << 20
        got.append(len(piece))
        offset += len(piece)
    assert sum(got) == 64 << 20 and len(got) >= 8
