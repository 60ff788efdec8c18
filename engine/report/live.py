"""The report while flying: rewritten after each surfacing, never holding up the engine.

`ReportRefresher(config)` is an event sink (`Engine.add_sink`). An event that changes
what the report draws (a surfacing, a plan, an upload, a delivery) only marks its
glider as due: the call returns at once. A thread of the refresher's own waits until
the glider's events have been quiet for a moment (a surfacing brings several in a
burst), then runs `genios report` for it as a process of its own, at low priority:
matplotlib never runs in the engine's process, so it competes neither for the engine's
interpreter lock nor, on a busy machine, for its CPU, and whatever goes wrong there
stays there (a render is the very command a pilot runs, so it fails the same way, in
one line). One render at a time; renders asked for meanwhile collapse into one.

A render that fails is logged once, with its reason, until one succeeds again
("report refreshed again"); the engine flies on either way. Each glider's files go to
`<report.out>/<glider>/` (default `<state_dir>/report/<glider>/`).
"""
from __future__ import annotations

import logging
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

from engine.journal import events as ev

log = logging.getLogger("genios.report")

# Events after which the report shows something new.
REDRAW_ON = (ev.SURFACING, ev.PLAN, ev.UPLOAD, ev.DELIVERY, ev.DECISION)
QUIET_S = 1.0             # wait for a glider's burst of events to end before drawing
RENDER_TIMEOUT_S = 300.0  # a render still running after this is stopped (and reported)
FINISH_S = 30.0           # on close, how long renders already asked for may take to finish
WORKER_NICE = 10          # how much nicer the render process is than the engine


def report_folder(config, glider: str) -> Path:
    out = config.report.out if config.report is not None and config.report.out is not None \
        else config.state_dir / "report"
    return Path(out) / glider


class ReportRefresher:
    def __init__(self, config, *, quiet_s: float = QUIET_S, timeout_s: float = RENDER_TIMEOUT_S):
        self.config = config
        self.quiet_s = quiet_s
        self.timeout_s = timeout_s
        self._due: dict[str, float] = {}        # glider -> monotonic time of its latest event
        self._lock = threading.Lock()
        self._wake = threading.Event()
        self._stop = False
        self._deadline: float | None = None     # set by close(): finish what is due by then
        self._failing: dict[str, str] = {}      # glider -> the failure already logged
        self._process = None
        self.attempts = 0                       # renders tried ...
        self.renders = 0                        # ... and those that wrote the report
        self._thread = threading.Thread(target=self._run, name="report-refresher", daemon=True)
        self._thread.start()

    # --- the sink: called from the engine's main thread, returns at once --------------------

    def __call__(self, event: ev.Event) -> None:
        if event.kind in REDRAW_ON:
            self.request(event.glider)

    def request(self, glider: str) -> None:
        with self._lock:
            if not self._stop:
                self._due[glider] = time.monotonic()
        self._wake.set()

    # --- the refresher's thread ----------------------------------------------------------------

    def _run(self) -> None:
        while True:
            glider, wait_s = self._next()
            if glider is None and wait_s is None:
                return
            if glider is None:
                self._wake.wait(wait_s)
                self._wake.clear()
                continue
            self._render(glider)

    def _next(self) -> tuple[str | None, float | None]:
        """(glider to draw now, None) | (None, seconds to wait) | (None, None): done."""
        with self._lock:
            now = time.monotonic()
            if self._deadline is not None and (now >= self._deadline or not self._due):
                return None, None
            closing = self._deadline is not None
            for glider, last in sorted(self._due.items(), key=lambda kv: kv[1]):
                if closing or now - last >= self.quiet_s:
                    del self._due[glider]
                    return glider, None
            if not self._due:
                return None, 3600.0
            return None, max(self.quiet_s - (now - min(self._due.values())), 0.01)

    def _render(self, glider: str) -> None:
        """`genios report` for the glider, as a process of its own (what a pilot would run, one line on failure)."""
        out = report_folder(self.config, glider)
        command = [sys.executable, "-m", "engine.cli", "report", "--config", str(self.config.path),
                   "--state-dir", str(self.config.state_dir), "--glider", glider, "--out", str(out)]
        try:
            # A process group of its own: a Ctrl-C meant for the engine is not this process's (the engine
            # stops it). Not a session of its own: Linux schedules each session as a group with an equal
            # share of CPU, whatever its nice value, and the render would compete with the engine as equal.
            process = subprocess.Popen(command, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                       stderr=subprocess.PIPE, process_group=0)
        except OSError as exc:
            self.attempts += 1
            self._failed(glider, out, f"cannot start the report renderer: {exc.strerror or exc}")
            return
        try:   # below the engine, however nice the engine itself is
            nice = min(os.getpriority(os.PRIO_PROCESS, 0) + WORKER_NICE, 19)
            os.setpriority(os.PRIO_PROCESS, process.pid, nice)
        except OSError:
            pass
        self._process = process
        try:
            _, stderr = process.communicate(timeout=self._join_s())
            error = None if process.returncode == 0 else _one_line(stderr, process.returncode)
        except subprocess.TimeoutExpired:
            process.kill()
            process.communicate()
            error = ("stopped unfinished: the engine is stopping" if self._deadline is not None
                     else f"the render took longer than {self.timeout_s:.0f} s and was stopped")
        self._process = None
        self.attempts += 1
        if error:
            self._failed(glider, out, error)
        else:
            self.renders += 1
            if self._failing.pop(glider, None) is not None:
                log.info("%s: report refreshed again in %s", glider, out)

    def _join_s(self) -> float:
        if self._deadline is None:
            return self.timeout_s
        return max(min(self.timeout_s, self._deadline - time.monotonic()), 0.0)

    def _failed(self, glider: str, out: Path, error: str) -> None:
        if glider not in self._failing:
            log.warning("%s: report not refreshed in %s: %s (the engine flies on; said once until a report "
                        "is written again)", glider, out, error)
        self._failing[glider] = error

    # --- stopping -----------------------------------------------------------------------------

    def close(self, finish_s: float | None = None) -> None:
        """Stop taking requests; draw what is already due (for up to `finish_s`, default FINISH_S), then stop."""
        finish_s = FINISH_S if finish_s is None else finish_s
        with self._lock:
            self._stop = True
            self._deadline = time.monotonic() + finish_s
        self._wake.set()
        self._thread.join(finish_s + 5.0)
        process = self._process
        if process is not None and process.poll() is None:
            process.kill()


def _one_line(stderr: bytes, status: int) -> str:
    """What `genios report` said (one line each, "genios report: ..."), as one line."""
    lines = [line.strip() for line in stderr.decode(errors="replace").splitlines() if line.strip()]
    lines = [line.removeprefix("genios report: ") for line in lines]
    return "; ".join(lines) or f"the report renderer ended with exit status {status}"
