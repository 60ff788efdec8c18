"""The pilot's screen over a slow link: how soon it is up, how fast news reaches it, what idling costs.

Everything runs for real: an engine process (`genios engine run`, started in the
background as `genios tui` does) on a local dockserver tree of unit_1033, and `genios
tui` in a pseudo-terminal of 120x40 (TERM=xterm-256color), whose every output byte is
read and counted. Beside it, in the same pseudo-terminal size and at the same time, the
baseline: the smallest Textual app (one line of text), Textual's own floor.

1. Time to first full screen: from starting `genios tui` until its output holds the four
   panes with the glider's fix. Baseline: the one-line Textual app until its line shows.
2. Engine to screen, a surfacing: a relived real log is written into logs/ and the engine
   asked to poll; from the write until the new fix time is on the TUI's screen (median
   of REPS surfacings). Baseline, the same surfacings: until the engine's `surfacing`
   event reaches a bare control-socket client (the engine's share of the latency).
3. CPU while idle, % of one core, over IDLE_S with no news (target < 2 %), TUI beside
   the baseline app.
4. Bytes written to the terminal per idle minute, TUI beside the baseline app.

    python tests/benchmarks/bench_tui.py [--json]
"""
from __future__ import annotations

import fcntl
import os
import pty
import select
import statistics
import struct
import subprocess
import sys
import tempfile
import termios
import time
from datetime import timedelta
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

from bench_engine import GLIDER, REAL_LOG, logs_dir, make_site  # noqa: E402  (the same unit_1033 tree)
from engine.control.client import ControlClient  # noqa: E402
from engine.control.launch import start_engine  # noqa: E402
from engine.slocum.dialog import parse_log_bytes  # noqa: E402
from genios_tui.render.text import utc_short  # noqa: E402
from tests.relive import relive_bytes, relive_name, shift_to_now  # noqa: E402
from tests.benchmarks.figures import arguments, show  # noqa: E402

SIZE = (120, 40)
REPS = 5
IDLE_S = 60.0          # a whole minute: the clock and the ages tick once in it
WAIT_S = 60.0
IDLE_CPU_TARGET_PCT = 2.0
BASELINE_APP = (
    "from textual.app import App\n"
    "from textual.widgets import Static\n"
    "class Bare(App):\n"
    "    def compose(self):\n"
    "        yield Static('bare textual app ready')\n"
    "Bare().run()\n"
)


class Terminal:
    """A process on a pseudo-terminal of its own; every byte it writes is kept, with when it came."""

    def __init__(self, command: list[str], cwd: Path):
        self.master, slave = pty.openpty()
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", SIZE[1], SIZE[0], 0, 0))
        env = dict(os.environ, TERM="xterm-256color", COLUMNS=str(SIZE[0]), LINES=str(SIZE[1]))
        self.started = time.perf_counter()
        self.process = subprocess.Popen(command, stdin=slave, stdout=slave, stderr=slave, cwd=cwd, env=env,
                                        start_new_session=True, close_fds=True)
        os.close(slave)
        self.output = bytearray()

    def pump(self, timeout_s: float = 0.05) -> None:
        ready, _, _ = select.select([self.master], [], [], timeout_s)
        if ready:
            try:
                self.output += os.read(self.master, 65536)
            except OSError:
                pass

    def cpu_s(self) -> float:
        fields = Path(f"/proc/{self.process.pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")

    def close(self) -> None:
        self.process.terminate()
        try:
            self.process.wait(10)
        except subprocess.TimeoutExpired:
            self.process.kill()
        os.close(self.master)


def pump_all(terminals, until, what: str) -> float:
    deadline = time.perf_counter() + WAIT_S
    while not until():
        if time.perf_counter() > deadline:
            raise SystemExit(f"bench_tui: timed out waiting for {what}")
        for t in terminals:
            t.pump(0.01)
    return time.perf_counter()


def drop(root: Path, shift: timedelta) -> tuple[Path, str]:
    """Write the real log, relived by `shift`, into logs/; returns it and its fix time as the panes write it."""
    data = relive_bytes(REAL_LOG.read_bytes(), shift)
    name = relive_name(REAL_LOG.name, shift)
    fix = parse_log_bytes(data, name).surfacings[0].fix_time
    path = logs_dir(root) / name
    path.write_bytes(data)
    return path, utc_short(fix.isoformat())


def next_event(client: ControlClient, what: str):
    while True:
        message = client.read(WAIT_S)
        if message is None:
            raise SystemExit(f"bench_tui: no {what} event from the engine")
        if message["type"] == "event" and message["event"]["what"] == what:
            return


def run() -> tuple[list[dict], str]:
    if not REAL_LOG.exists():
        raise SystemExit(f"bench_tui: the real log {REAL_LOG} is absent (set GENIOS_SHARED_DATA)")
    with tempfile.TemporaryDirectory(prefix="bench_tui_") as tmp:
        root = Path(tmp)
        config = make_site(root)
        now_shift = shift_to_now()
        # The real log's fix is 4.75 h before the relived "now": move each copy to within the last 3 h.
        drop(root, now_shift + timedelta(hours=2))      # one surfacing on screen from the start
        start_engine(config, root / "state")
        terminals, watcher = [], None
        try:
            watcher = ControlClient.connect(root / "state", client="bench", after=0)   # from the first event
            next_event(watcher, "surfacing")
            base = Terminal([sys.executable, "-c", BASELINE_APP], REPO)
            terminals.append(base)
            base_up = pump_all(terminals, lambda: b"bare textual app ready" in base.output, "the bare app") \
                - base.started
            tui = Terminal([sys.executable, "-m", "engine.cli", "tui", "--config", str(config)], REPO)
            terminals.append(tui)
            tui_up = pump_all(terminals, lambda: all(m in tui.output for m in (
                b"Glider status", b"Surfacing log", b"Track", b"Flow comparison", b"61.45848N")),
                "the TUI's first full screen") - tui.started

            to_screen, to_client = [], []
            for k in range(REPS):
                seen = len(tui.output)
                _, marker = drop(root, now_shift + timedelta(hours=3, minutes=20 * k))
                written = time.perf_counter()
                watcher.send_command("poll", GLIDER)
                next_event(watcher, "surfacing")
                to_client.append(time.perf_counter() - written)
                shown = pump_all(terminals, lambda: marker.encode() in tui.output[seen:], f"surfacing {marker}")
                to_screen.append(shown - written)
                next_event(watcher, "plan verified")   # let the cycle finish before the next one
            # Idle: no news for IDLE_S (the engine still polls every second; ages tick once a minute).
            pump_all(terminals, lambda: False if time.perf_counter() < shown + 3 else True, "settling")
            cpu0 = [t.cpu_s() for t in terminals]
            bytes0 = [len(t.output) for t in terminals]
            t0 = time.perf_counter()
            pump_all(terminals, lambda: time.perf_counter() - t0 >= IDLE_S, "the idle window")
            idle_s = time.perf_counter() - t0
            cpu = [(t.cpu_s() - c) / idle_s * 100 for t, c in zip(terminals, cpu0)]
            per_min = [(len(t.output) - b) * 60 / idle_s for t, b in zip(terminals, bytes0)]
        finally:
            for t in terminals:
                t.close()
            if watcher is not None:
                watcher.close()
            subprocess.run([sys.executable, "-m", "engine.cli", "engine", "stop", "--config", str(config)],
                           capture_output=True, timeout=120, cwd=REPO)
    screen, client = statistics.median(to_screen), statistics.median(to_client)
    figures = [
        {"name": "time to first full screen: `genios tui` attaching to a running engine, 120x40",
         "value": round(tui_up, 3), "unit": "s",
         "baseline": {"name": "a one-line Textual app until its line shows", "value": round(base_up, 3)},
         "ratio": round(tui_up / base_up, 2), "target": None},
        {"name": f"engine to screen: a surfacing written to logs/ until its fix time is on the TUI (median of {REPS})",
         "value": round(screen, 3), "unit": "s",
         "baseline": {"name": "until the engine's surfacing event reaches a bare socket client", "value": round(client, 3)},
         "ratio": round(screen / client, 2), "target": None},
        {"name": f"CPU while idle ({IDLE_S:g} s, no news)", "value": round(cpu[1], 2), "unit": "% of a core",
         "baseline": {"name": "a one-line Textual app, idle at the same time", "value": round(cpu[0], 2)},
         "ratio": round(cpu[1] / cpu[0], 2) if cpu[0] else None, "target": f"< {IDLE_CPU_TARGET_PCT:g} %"},
        {"name": "bytes written to the terminal per idle minute", "value": round(per_min[1]), "unit": "bytes/min",
         "baseline": {"name": "a one-line Textual app, idle at the same time", "value": round(per_min[0])},
         "ratio": round(per_min[1] / per_min[0], 2) if per_min[0] else None, "target": None},
    ]
    text = "\n".join([
        f"first full screen: {tui_up:.2f} s (bare Textual app: {base_up:.2f} s)",
        f"engine to screen, a surfacing: median {screen * 1000:.0f} ms over {REPS} (min {min(to_screen) * 1000:.0f}, "
        f"max {max(to_screen) * 1000:.0f}); the engine's own share, to a bare client: {client * 1000:.0f} ms",
        f"CPU while idle: {cpu[1]:.2f} % of a core (bare app {cpu[0]:.2f} %); target < {IDLE_CPU_TARGET_PCT:g} %: "
        f"{'met' if cpu[1] < IDLE_CPU_TARGET_PCT else 'NOT met'}",
        f"bytes to the terminal per idle minute: {per_min[1]:.0f} (bare app {per_min[0]:.0f})",
    ])
    return figures, text


def main() -> int:
    args = arguments(__doc__).parse_args()
    figures, text = run()
    show(figures, args.json, text=text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
