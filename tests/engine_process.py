"""`genios engine run` in a process of its own, as a pilot starts it: for what only a real process shows
(SIGKILL, the lock the kernel drops, other processes reading the journal while it runs)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from tests.tests_paths import REPO_ROOT


def engine_process(config: Path, *extra: str, log: Path | None = None) -> subprocess.Popen:
    """The engine on `config` (and `extra` arguments). Its log lines (stderr) go to the file `log` when
    given, else to a text pipe (`proc.stderr.read()`); its stdout is not kept."""
    command = [sys.executable, "-m", "engine.cli", "engine", "run", "--config", str(config), *extra]
    if log is None:
        return subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                                cwd=REPO_ROOT)
    with open(log, "w") as log_file:
        return subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=log_file, cwd=REPO_ROOT)
