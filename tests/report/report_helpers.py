"""Running the real commands for the report tests (an importable module, unlike conftest.py)."""
from __future__ import annotations

import subprocess
from dataclasses import dataclass
from pathlib import Path

from tests import in_process
from tests_paths import CONFIG_DIR

MOORING = CONFIG_DIR / "sim-grays-reef-mooring.yaml"
LINE = CONFIG_DIR / "sim-grays-reef-line.yaml"


def genios(*args: str) -> subprocess.CompletedProcess:
    """The real command line through `engine.cli.main`, in this process (tests/in_process.py); the
    report command's run as a process of its own is tests/test_no_traceback.py's and the progress bar's."""
    return in_process.genios(*args, timeout_s=300)


@dataclass(frozen=True)
class Reported:
    config: Path
    journal: Path
    out: Path
    stdout: str


def fly_and_report(tmp: Path, config: Path, hours: float) -> Reported:
    run = tmp / "run"
    flown = genios("simulate", "--config", str(config), "--hours", str(hours), "--state-dir", str(run))
    assert flown.returncode == 0, flown.stderr
    out = tmp / "report"
    drawn = genios("report", "--config", str(config), "--state-dir", str(run), "--out", str(out))
    assert drawn.returncode == 0, drawn.stderr
    return Reported(config, run / "state" / "journal.sqlite", out, drawn.stdout)
