"""Run `genios ...` in this process: the real `engine.cli.main`, its stdout, stderr and exit status.

A fresh interpreter costs about a second of imports; most CLI tests only need what the pilot sees. One
subprocess test per command stays (tests/test_no_traceback.py) for what only a real process shows.
A command that blocks is stopped by an alarm, as the subprocess's timeout would (the alarm needs the main
thread, where pytest and its xdist workers run tests).
"""
from __future__ import annotations

import contextlib
import io
import logging
import os
import signal
import subprocess
import sys

TIMEOUT_S = 60


class Hung(BaseException):
    """The command did not return in time (BaseException: the CLI's catch-all must not turn it into a line)."""


@contextlib.contextmanager
def genios_logger_kept():
    """`setup_logging` takes over the "genios" logger; give it back as it was for the next test."""
    logger = logging.getLogger("genios")
    saved = logger.handlers[:], logger.level, logger.propagate
    try:
        yield
    finally:
        logger.handlers[:] = saved[0]
        logger.level, logger.propagate = saved[1], saved[2]


def genios(*args: str, timeout_s: float = TIMEOUT_S) -> subprocess.CompletedProcess:
    """`genios *args` as a pilot types it, as a CompletedProcess (GENIOS_DEBUG off: no traceback shown)."""
    from engine.cli import main

    out, err = io.StringIO(), io.StringIO()

    def hung(*_):
        raise Hung(f"genios {' '.join(args)} did not return within {timeout_s:g} s")

    previous = signal.signal(signal.SIGALRM, hung)
    debug = os.environ.pop("GENIOS_DEBUG", None)
    signal.setitimer(signal.ITIMER_REAL, timeout_s)
    try:
        with genios_logger_kept(), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(list(args))
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
        if debug is not None:
            os.environ["GENIOS_DEBUG"] = debug
    return subprocess.CompletedProcess(["genios", *args], code, out.getvalue(), err.getvalue())


def genios_process(*args: str, cwd=None, stdout=subprocess.PIPE, timeout_s: float = TIMEOUT_S
                   ) -> subprocess.CompletedProcess:
    """`genios *args` in a fresh interpreter: the smoke test of a command as a process."""
    return subprocess.run([sys.executable, "-m", "engine.cli", *args], stdout=stdout, stderr=subprocess.PIPE,
                          text=True, cwd=cwd, timeout=timeout_s, env={**os.environ, "GENIOS_DEBUG": ""})
