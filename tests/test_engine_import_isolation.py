"""The engine runs headless on a dockserver host: nothing under engine/ may pull in the TUI stack.

A fresh interpreter imports every module under engine/ and reports what it tried
to import. Attempts are recorded by a meta-path finder, so the test catches an
import of textual or rich even where they are not installed (an attempt wrapped
in try/except ImportError still counts: the engine must not depend on them at all).

And what a `genios` command on a shipped mission pays to start: its config names the demo
ADCIRC file, and finding it there must not import xarray and pandas (0.6 s of CPU a process).
"""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
FORBIDDEN = ("textual", "rich")

_PROBE = r"""
import importlib, json, pkgutil, sys, traceback

FORBIDDEN = set(sys.argv[1].split(","))
attempts = []

def importer():
    # The innermost engine module on the stack is the one asking for the import.
    frame = sys._getframe(2)
    while frame is not None:
        who = frame.f_globals.get("__name__", "")
        if who == "engine" or who.startswith("engine."):
            return who
        frame = frame.f_back
    return None

class Recorder:
    # Sees every top-level import before the real finders; never finds anything itself.
    def find_spec(self, name, path=None, target=None):
        if name in FORBIDDEN:
            attempts.append((name, importer()))
        return None

sys.meta_path.insert(0, Recorder())

failures = {}
def note_failure(name):
    failures[name] = traceback.format_exc(limit=3)

import engine
names = ["engine"]
for info in pkgutil.walk_packages(engine.__path__, "engine.", onerror=note_failure):
    if info.name.rpartition(".")[2] != "__main__":   # importing one would run the program
        names.append(info.name)
for name in names:
    try:
        importlib.import_module(name)
    except BaseException:
        note_failure(name)

print(json.dumps({
    "walked": names,
    "attempts": attempts,
    "loaded": sorted(m for m in sys.modules if m.partition(".")[0] in FORBIDDEN),
    "failures": failures,
}))
"""


def _probe() -> dict:
    done = subprocess.run(
        [sys.executable, "-c", _PROBE, ",".join(FORBIDDEN)],
        capture_output=True, text=True, cwd=REPO_ROOT, timeout=120,
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_no_engine_module_imports_the_tui_stack():
    result = _probe()

    # The walk really covered the engine, so an empty answer cannot pass by accident.
    walked = set(result["walked"])
    for key in ("engine.run.cycle", "engine.run.loop", "engine.cli", "engine.slocum.dialog",
                "engine.slocum.goto", "engine.checks.safety", "engine.journal.store", "engine.dockserver.local"):
        assert key in walked, f"{key} was not found by the walk over engine/"
    assert len(walked) >= 20

    assert result["failures"] == {}, "modules under engine/ that do not import:\n" + "\n".join(
        f"{name}:\n{tb}" for name, tb in result["failures"].items())
    assert result["attempts"] == [], "engine modules that try to import the TUI stack (module, while importing): " \
        + ", ".join(f"{name} (from {who})" for name, who in result["attempts"])
    assert result["loaded"] == []


_LOAD = r"""
import json, sys
from engine.config import load_config
config = load_config(sys.argv[1])
print(json.dumps({"gliders": [g.name for g in config.gliders],
                  "loaded": sorted(m for m in ("xarray", "pandas") if m in sys.modules)}))
"""


def test_a_shipped_simulation_reads_its_demo_adcirc_file_without_xarray():
    # every `genios` command on the shipped missions loads their config, which names the demo ADCIRC
    # file; only a process that finds it missing (or written from other settings) writes it, with xarray
    config = str(REPO_ROOT / "config" / "sim-grays-reef-mooring.yaml")
    for _ in range(2):      # the first may write the file (a fresh clone); the second finds it there
        done = subprocess.run([sys.executable, "-c", _LOAD, config], capture_output=True, text=True,
                              cwd=REPO_ROOT, timeout=120)
        assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout.strip().splitlines()[-1])
    assert result["gliders"] == ["usf-sam"]
    assert result["loaded"] == [], f"loading {config} imported {result['loaded']}"


_LOAD_ASTAR = r"""
import json, sys
from engine.config import load_config
config = load_config(sys.argv[1])
print(json.dumps({"planner": config.gliders[0].mission.planner, "numba": "numba" in sys.modules}))
"""


def test_a_config_that_plans_a_star_is_read_without_numba():
    # numba (the A* search's compiled loops) takes most of a second to import: only a search imports it
    config = str(REPO_ROOT / "config" / "bench-jet-crossing.yaml")
    done = subprocess.run([sys.executable, "-c", _LOAD_ASTAR, config], capture_output=True, text=True,
                          cwd=REPO_ROOT, timeout=120)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout.strip().splitlines()[-1]) == {"planner": "astar", "numba": False}
