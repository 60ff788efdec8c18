import subprocess
import sys

import pytest

from engine.run.lock import GliderLock, LockHeld


def test_a_second_holder_is_refused_naming_the_glider(tmp_path):
    first = GliderLock(tmp_path, "usf-sam")
    first.acquire()
    try:
        with pytest.raises(LockHeld, match="usf-sam"):
            GliderLock(tmp_path, "usf-sam").acquire()
        GliderLock(tmp_path, "other").acquire()  # other gliders are independent
    finally:
        first.release()
    GliderLock(tmp_path, "usf-sam").acquire()


def test_lock_held_by_another_process_and_freed_when_it_dies(tmp_path):
    code = (
        "import sys, time; from engine.run.lock import GliderLock; "
        f"l = GliderLock({str(tmp_path)!r}, 'usf-sam'); l.acquire(); print('held', flush=True); time.sleep(60)"
    )
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "held"
        probe = GliderLock(tmp_path, "usf-sam")
        assert probe.is_held_elsewhere()
        assert probe.holder_pid() == proc.pid
        with pytest.raises(LockHeld, match=f"pid {proc.pid}"):
            probe.acquire()
    finally:
        proc.kill()
        proc.wait()
    assert not GliderLock(tmp_path, "usf-sam").is_held_elsewhere()  # SIGKILL released it
