"""Running the real commands for the report tests (an importable module, unlike conftest.py)."""
from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from tests_paths import CONFIG_DIR, REPO_ROOT

MOORING = CONFIG_DIR / "sim-grays-reef-mooring.yaml"
LINE = CONFIG_DIR / "sim-grays-reef-line.yaml"


def genios(*args: str, **kwargs) -> subprocess.CompletedProcess:
    """The real command, in a fresh interpreter."""
    env = {**os.environ, "PYTHONPATH": str(REPO_ROOT)}
    return subprocess.run([sys.executable, "-m", "engine.cli", *args], capture_output=True, text=True,
                          cwd=REPO_ROOT, env=env, timeout=300, **kwargs)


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
