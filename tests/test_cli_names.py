"""Renamed commands keep their old names: a pilot's script written for `genios sim` still runs, told once."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MOORING = ROOT / "config" / "sim-grays-reef-mooring.yaml"


def _gsim(name: str, tmp: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "engine.cli", name, "run", "--config", str(MOORING), "--hours", "5",
                           "--dockserver", str(tmp / name), "--json"], cwd=ROOT, capture_output=True, text=True,
                          timeout=300)


def test_genios_sim_is_genios_gsim_with_a_note(tmp_path):
    new, old = _gsim("gsim", tmp_path), _gsim("sim", tmp_path)
    assert new.returncode == 0 and old.returncode == 0, (new.stderr, old.stderr)
    assert json.loads(old.stdout)["surfacings"] == json.loads(new.stdout)["surfacings"] != []
    assert "genios sim is now genios gsim" in old.stderr and "genios sim" not in new.stderr
