"""Running an alert command with its input, its output and its life all bounded.

`subprocess.communicate` keeps every byte a command writes (an alert script that
dumped 300 MB on stderr took the engine to 925 MB) and, after a timeout, waits for
the pipe's end, which a child that left the command's session (`setsid`) and kept
stderr can hold for as long as it lives: the channel stayed "pending" all that time.

Here stderr is read as it comes and only its first `keep` bytes are kept (the error
shows one line of it anyway); the rest is counted and dropped. The command runs in a
session of its own, so at the deadline its whole process group is killed. Once the
command itself has exited, its output is read for EXIT_GRACE_S more at most, within
the deadline: whatever still holds the pipe after that is not waited for.
"""
from __future__ import annotations

import os
import selectors
import signal
import subprocess
import time
from dataclasses import dataclass

KEEP_BYTES = 64 * 1024   # of a command's stderr: far more than the one line an error shows
EXIT_GRACE_S = 1.0       # reading on after the command exited: what it wrote is already in the pipe
_POLL_S = 0.1            # how often the command's exit is looked for when the system has no pidfd


@dataclass(frozen=True)
class Finished:
    status: int | None        # the exit status; None when it was killed at the deadline
    stderr: bytes             # the first `keep` bytes it wrote on stderr
    stderr_bytes: int         # how many it wrote in all (as far as they were read)


def run_bounded(argv: list[str], stdin: bytes, timeout_s: float, keep: int = KEEP_BYTES) -> Finished:
    """Run `argv` with `stdin` on its standard input; OSError when it cannot start (as Popen raises)."""
    proc = subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            start_new_session=True, close_fds=True)
    deadline = time.monotonic() + timeout_s
    kept, total = bytearray(), 0
    exited_at = None
    with selectors.DefaultSelector() as sel:
        exit_fd = _pidfd(proc.pid)
        if exit_fd is not None:
            sel.register(exit_fd, selectors.EVENT_READ, "exit")
        os.set_blocking(proc.stderr.fileno(), False)
        sel.register(proc.stderr, selectors.EVENT_READ, "err")
        pending = memoryview(stdin)
        if pending:
            os.set_blocking(proc.stdin.fileno(), False)
            sel.register(proc.stdin, selectors.EVENT_WRITE, "in")
        else:
            proc.stdin.close()
        try:
            while True:
                now = time.monotonic()
                if exited_at is None and proc.poll() is not None:
                    exited_at = now
                until = deadline if exited_at is None else min(deadline, exited_at + EXIT_GRACE_S)
                reading = any(k.data == "err" for k in sel.get_map().values())
                if now >= until or (not reading and exited_at is not None):
                    break
                if not reading:         # stderr closed, the command runs on: wait for its exit
                    try:
                        proc.wait(until - now)
                    except subprocess.TimeoutExpired:
                        pass
                    continue
                wait = until - now if exit_fd is not None or exited_at is not None else min(until - now, _POLL_S)
                for key, _ in sel.select(wait):
                    if key.data == "exit":
                        sel.unregister(exit_fd)
                    elif key.data == "in":
                        try:
                            pending = pending[os.write(proc.stdin.fileno(), pending):]
                        except (BrokenPipeError, BlockingIOError) as exc:
                            if isinstance(exc, BrokenPipeError):
                                pending = pending[:0]   # it did not want its input: its exit status will say
                        if not pending:
                            sel.unregister(proc.stdin)
                            proc.stdin.close()
                    else:
                        try:
                            data = os.read(proc.stderr.fileno(), 65536)
                        except BlockingIOError:
                            continue
                        if not data:
                            sel.unregister(proc.stderr)
                            continue
                        total += len(data)
                        kept += data[:max(0, keep - len(kept))]
        finally:
            if exit_fd is not None:
                os.close(exit_fd)
            for pipe in (proc.stdin, proc.stderr):
                try:
                    pipe.close()
                except OSError:
                    pass
    status = proc.poll()
    if status is None:
        try:
            os.killpg(proc.pid, signal.SIGKILL)     # the command and whatever it started in its session
        except OSError:
            pass
        proc.wait()
    return Finished(status, bytes(kept), total)


def _pidfd(pid: int) -> int | None:
    """A descriptor that becomes readable when `pid` exits (Linux 5.3+), or None."""
    try:
        return os.pidfd_open(pid)
    except (AttributeError, OSError):
        return None
