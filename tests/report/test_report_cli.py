"""`genios report` in front of a pilot: one clear line and exit 2 when there is nothing to draw or
nowhere to draw it, and a progress bar on a terminal (only there)."""
from __future__ import annotations

import io
import os
import pty
import select
import shutil
import subprocess
import sys

import pytest

from engine.journal.store import Journal
from engine.report.progress import TerminalProgress
from tests_paths import REPO_ROOT

from report_helpers import MOORING, genios


def refused(result: subprocess.CompletedProcess) -> str:
    assert result.returncode == 2, result
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("genios report: "), result.stderr
    assert "Traceback" not in result.stderr
    return lines[0]


def test_no_journal_is_one_line_naming_it(tmp_path):
    line = refused(genios("report", "--config", str(MOORING), "--state-dir", str(tmp_path / "empty"),
                          "--out", str(tmp_path / "out")))
    assert f"no journal at {tmp_path / 'empty' / 'journal.sqlite'}" in line
    assert not (tmp_path / "out").exists()


def test_a_journal_with_no_surfacing_yet_is_one_line(tmp_path):
    Journal(tmp_path / "state" / "journal.sqlite").close()     # the engine started; the glider has not called
    line = refused(genios("report", "--config", str(MOORING), "--state-dir", str(tmp_path / "state"),
                          "--out", str(tmp_path / "out")))
    assert "holds no surfacing of usf-sam yet" in line and str(tmp_path / "state" / "journal.sqlite") in line


def test_a_journal_that_went_missing_is_not_swapped_for_another(mooring_day, tmp_path):
    """A state folder that held a journal says so, even when a simulation's state/ sits inside it."""
    folder = tmp_path / "deployment"
    shutil.copytree(mooring_day.journal.parent.parent, folder)    # a kept `genios simulate` folder ...
    (folder / ".genios-journal-id").write_text("0123abcd\n")      # ... that itself once held a journal
    line = refused(genios("report", "--config", str(MOORING), "--state-dir", str(folder), "--out",
                          str(tmp_path / "out")))
    assert "is missing, but this state folder held one" in line


def test_an_out_folder_that_cannot_be_made_is_one_line(mooring_day, tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    line = refused(genios("report", "--config", str(MOORING), "--state-dir", str(mooring_day.journal.parent),
                          "--out", str(blocker / "report")))
    assert f"cannot make the report folder {blocker / 'report'}" in line


def test_an_unknown_glider_is_one_line(mooring_day, tmp_path):
    line = refused(genios("report", "--config", str(MOORING), "--state-dir", str(mooring_day.journal.parent),
                          "--glider", "usf-bass", "--out", str(tmp_path / "out")))
    assert "no glider named 'usf-bass' (configured: usf-sam)" in line


@pytest.mark.slow
def test_the_state_folder_may_be_the_one_genios_simulate_kept(mooring_day, tmp_path):
    """Both the simulate folder and its state/ subfolder find the same journal."""
    for i, folder in enumerate((mooring_day.journal.parent.parent, mooring_day.journal.parent)):
        out = tmp_path / f"out{i}"
        done = genios("report", "--config", str(MOORING), "--state-dir", str(folder), "--out", str(out))
        assert done.returncode == 0, done.stderr
        assert (out / "surfacings.csv").read_bytes() == (mooring_day.out / "surfacings.csv").read_bytes()


# --- the progress bar ------------------------------------------------------------------------------


def test_progress_bar_draws_one_line_on_a_terminal(mooring_day, tmp_path):
    """The real command on a real pseudo-terminal: the bar rewrites one line, then clears it."""
    master, slave = pty.openpty()
    env = {**os.environ, "PYTHONPATH": str(REPO_ROOT)}
    process = subprocess.Popen(
        [sys.executable, "-m", "engine.cli", "report", "--config", str(MOORING), "--state-dir",
         str(mooring_day.journal.parent), "--out", str(tmp_path / "out")],
        stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=slave, cwd=REPO_ROOT, env=env)
    os.close(slave)
    screen = b""
    while True:
        ready, _, _ = select.select([master], [], [], 120)
        if not ready:
            break
        try:
            chunk = os.read(master, 4096)
        except OSError:          # the command ended: the terminal closed
            break
        if not chunk:
            break
        screen += chunk
    os.close(master)
    stdout, _ = process.communicate(timeout=120)
    assert process.returncode == 0
    text = screen.decode()
    assert "genios report: [" in text and "flow.csv" in text
    assert "\n" not in text                                     # one line, rewritten in place
    assert text.endswith("\r")                                  # cleared before the command's own output
    assert len(stdout.decode().split()) == 6


def test_progress_stays_silent_off_a_terminal_and_for_quick_work():
    pipe = io.StringIO()
    bar = TerminalProgress("genios report", pipe, delay_s=0.0)
    bar(1, 7, "track.png")
    bar.close()
    assert pipe.getvalue() == ""

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    now = [0.0]
    term = Terminal()
    quick = TerminalProgress("genios report", term, delay_s=0.5, clock=lambda: now[0])
    quick(1, 7, "track.png")
    assert term.getvalue() == ""           # under half a second: nothing
    now[0] = 2.0
    quick(3, 7, "offsets.png")
    quick(7, 7, "done")
    quick.close()
    frames = term.getvalue().split("\r")
    assert frames[1].startswith("genios report: [########------------]  3/7 offsets.png")
    assert frames[2].startswith("genios report: [####################]  7/7 done")
    assert frames[-1] == "" and frames[-2].strip() == ""         # the line is blanked at the end


@pytest.mark.parametrize("args", [["report", "--help"], ["--help"]])
def test_help_does_not_load_matplotlib(args):
    probe = ("import sys; from engine.cli import main\n"
             f"try:\n    main({args!r})\nexcept SystemExit:\n    pass\n"
             "print(sorted(m for m in sys.modules if m.split('.')[0] == 'matplotlib'))")
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=REPO_ROOT, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "[]"
