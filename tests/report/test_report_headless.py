"""Figures on a dockserver host: no display ever, and matplotlib only where the report is drawn."""
from __future__ import annotations

import ast
import os
import subprocess
import sys

import pytest

from tests_paths import REPO_ROOT

from report_helpers import MOORING

ENGINE = REPO_ROOT / "engine"


def test_only_the_report_package_imports_matplotlib():
    offenders = []
    for path in sorted(ENGINE.rglob("*.py")):
        module = ".".join(path.relative_to(REPO_ROOT).with_suffix("").parts)
        if module.startswith("engine.report."):
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            offenders += [f"{module} imports {n}" for n in names if n.split(".")[0] == "matplotlib"]
    assert offenders == []


def test_the_engine_and_the_report_api_load_without_matplotlib():
    """The engine's cycle and a TUI importing write_report pay nothing for plotting until a report is drawn."""
    probe = ("import sys, engine.run.loop, engine.run.cycle, engine.report, engine.report.live, engine.commands.report\n"
             "print(sorted(m for m in sys.modules if m.split('.')[0] == 'matplotlib'))")
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=REPO_ROOT, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


@pytest.mark.slow
def test_a_report_needs_no_display(mooring_day, tmp_path):
    """No DISPLAY, and a backend that would need one asked for: the Agg canvas is used regardless."""
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env.update(MPLBACKEND="TkAgg", PYTHONPATH=str(REPO_ROOT))
    probe = ("import sys\n"
             "from engine.config import load_config\n"
             "from engine.report.write import write_report\n"
             f"config = load_config({str(MOORING)!r}, state_dir={str(mooring_day.journal.parent)!r})\n"
             f"paths = write_report(config.journal_path, config, 'usf-sam', {str(tmp_path / 'out')!r})\n"
             "print(len(paths), sorted(m for m in sys.modules if m.startswith(('tkinter', '_tkinter'))))")
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=REPO_ROOT, env=env,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "6 []"
    assert (tmp_path / "out" / "track.png").read_bytes() == (mooring_day.out / "track.png").read_bytes()
