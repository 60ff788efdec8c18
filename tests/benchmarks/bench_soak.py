"""Soak: a day of a simulated mission under a pilot's machine's traffic, and not one write lost.

The real engine (`genios engine run`, its own process) flies the shipped Gray's Reef mooring
live (on a uniform ocean: this is about the journal, not navigation) for `--hours` simulated
hours at `--speedup`. Beside it, as on a shore computer: the watchdog every 5 s (it opens the
journal read-write, as `config/genios-watchdog.timer` runs it), the TUI's link attached the
whole time, and, after a quiet first phase, 50 clients that each attach, take a snapshot and
leave, once a second. Every 2 s a process sharing no code with the engine reads the journal
file and checks every upload and surfacing the engine's log has claimed so far. At the end the
engine is SIGKILLed, the claims are checked once more, and `engine run --once` must know every
goto file it wrote.

Figures, each beside its baseline from the same run:
- writes lost: claims (surfacings recorded, plans verified) missing for another process; of all claims;
- surfacings missed: simulated connections the journal has no surfacing for; of all connections;
- snapshot time p95 with the 50 clients and the watchdog; with the TUI alone (the quiet phase);
- the engine's peak memory; its memory at the end of the quiet phase.

    python tests/benchmarks/bench_soak.py [--json] [--hours 24] [--speedup 960]

The defaults fly 24 simulated hours at 960x (90 s of wall time, inside a benchmark's two
minutes); `--speedup 240` is the pace of `make run` (6 minutes).
"""
from __future__ import annotations

import json
import re
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

import yaml  # noqa: E402

from engine.control.client import ControlClient, EngineNotRunning  # noqa: E402
from tests.engine_process import engine_process  # noqa: E402
from tests.benchmarks.figures import arguments, show  # noqa: E402

MOORING = REPO / "config" / "sim-grays-reef-mooring.yaml"
CLIENTS = 50
QUIET_S = 10.0
WATCHDOG_EVERY_S = 5.0
CHECK_EVERY_S = 2.0
UPLOADED = re.compile(r"plan (\d+) uploaded and verified")
SURFACED = re.compile(r"surfacing at \S+ \S+ \(fix (\S+)\)")
OUTSIDE_READER = """
import json, sqlite3, sys
db = sqlite3.connect(f"file:{sys.argv[1]}?mode=ro", uri=True)
plans = dict(db.execute("SELECT id, state FROM plans").fetchall())
fixes = [r[0] for r in db.execute("SELECT fix_time FROM surfacings")]
print(json.dumps({"plans": plans, "fixes": fixes}))
"""
AFTER_VERIFIED = ("verified", "delivered", "withdrawn", "superseded")


def _config(work: Path, speedup: float) -> Path:
    data = yaml.safe_load(MOORING.read_text())
    flow = {"type": "uniform", "speed_mps": 0.1, "toward_deg": 30}
    data.update(state_dir=str(work / "state"), poll_interval_s=2)
    data["gliders"][0]["flow"] = flow
    data["gliders"][0]["safety"].pop("max_forecast_age_h", None)
    data["simulation"]["speedup"] = speedup
    data["simulation"]["gliders"][0]["flow"] = flow
    path = work / "soak.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _outside_view(journal: Path) -> dict:
    done = subprocess.run([sys.executable, "-c", OUTSIDE_READER, str(journal)], capture_output=True, text=True,
                          timeout=60)
    if done.returncode != 0:
        return {"plans": {}, "fixes": []}
    view = json.loads(done.stdout)
    return {"plans": {int(k): v for k, v in view["plans"].items()}, "fixes": view["fixes"]}


def _lost(log_text: str, view: dict) -> tuple[int, int]:
    """(claims missing from the journal, claims) for the engine's log so far."""
    plans = [int(n) for n in UPLOADED.findall(log_text)]
    fixes = SURFACED.findall(log_text)
    seconds = {f[:19] for f in view["fixes"]}         # the log prints the fix to the second or finer
    lost = sum(view["plans"].get(p) not in AFTER_VERIFIED for p in plans)
    lost += sum(f[:19] not in seconds for f in fixes)
    return lost, len(plans) + len(fixes)


def _memory_kb(pid: int, field: str) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1])
    return 0


class Clients:
    """`n` clients, each attaching, reading to its snapshot and leaving, once a second."""

    def __init__(self, state: Path, n: int):
        self.state, self.n = state, n
        self.times: list[float] = []
        self.failures = 0
        self.stop = threading.Event()
        self.threads = [threading.Thread(target=self._run, daemon=True) for _ in range(n)]

    def start(self):
        for t in self.threads:
            t.start()
        return self

    def _run(self):
        while not self.stop.is_set():
            self.times.append(snapshot_time(self.state) or float("nan"))
            self.stop.wait(1.0)

    def close(self):
        self.stop.set()
        for t in self.threads:
            t.join(30)


def snapshot_time(state: Path) -> float | None:
    t0 = time.perf_counter()
    try:
        client = ControlClient.connect(state, client="soak")
    except EngineNotRunning:
        return None
    try:
        while True:
            message = client.read(30)
            if message is None:
                return None
            if message.get("type") == "snapshot":
                return time.perf_counter() - t0
    except Exception:  # noqa: BLE001 - a dropped client is counted, not fatal
        return None
    finally:
        client.close()


def p95(values: list[float]) -> float:
    good = sorted(v for v in values if v == v)
    return good[min(len(good) - 1, int(0.95 * len(good)))] if good else float("nan")


def run(hours: float, speedup: float) -> dict:
    from genios_tui.link import EngineLink

    with tempfile.TemporaryDirectory(prefix="genios-soak-") as tmp:
        work = Path(tmp)
        config = _config(work, speedup)
        cfg = ["--config", str(config)]
        state = work / "state"
        journal = state / "journal.sqlite"
        log_path = work / "engine.log"
        engine = engine_process(config, log=log_path)
        tui = EngineLink(state, lambda message: None)
        threading.Thread(target=tui.run, daemon=True).start()
        wall_s = hours * 3600.0 / speedup
        started = time.monotonic()
        quiet: list[float] = []
        clients = None
        worst_lost, next_watchdog, next_check, watchdogs, rss_quiet = 0, started, started, 0, 0
        try:
            while time.monotonic() - started < wall_s:
                now = time.monotonic()
                if engine.poll() is not None:
                    raise SystemExit(f"the engine stopped: {log_path.read_text()[-2000:]}")
                if now - started < QUIET_S:
                    quiet.append(snapshot_time(state) or float("nan"))
                elif clients is None:
                    rss_quiet = _memory_kb(engine.pid, "VmRSS")
                    clients = Clients(state, CLIENTS).start()
                if now >= next_watchdog:
                    subprocess.run([sys.executable, "-m", "engine.cli", "engine", "watchdog", *cfg], cwd=REPO,
                                   capture_output=True, timeout=60)
                    watchdogs += 1
                    next_watchdog = now + WATCHDOG_EVERY_S
                if now >= next_check and journal.exists():
                    lost, _ = _lost(log_path.read_text(), _outside_view(journal))
                    worst_lost = max(worst_lost, lost)
                    next_check = now + CHECK_EVERY_S
                time.sleep(0.5)
            peak = _memory_kb(engine.pid, "VmHWM")
        finally:
            if clients is not None:
                clients.close()
            tui.close()
            engine.send_signal(signal.SIGKILL)
            engine.wait(30)
        log_text = log_path.read_text()
        lost, claims = _lost(log_text, _outside_view(journal))
        lost = max(lost, worst_lost)
        connections = len(list((state / "dockserver" / "usf-sam" / "logs").glob("*.log")))
        recorded = len(_outside_view(journal)["fixes"])
        again = subprocess.run([sys.executable, "-m", "engine.cli", "engine", "run", "--once", *cfg], cwd=REPO,
                               capture_output=True, text=True, timeout=120)
        foreign = again.stderr.count("did not write")
        busy = clients.times if clients else []
        return {"figures": [
            {"name": f"writes lost across {hours:g} simulated h at {speedup:g}x, the watchdog every "
                     f"{WATCHDOG_EVERY_S:g} s ({watchdogs} runs), the TUI and {CLIENTS} clients, then a SIGKILL "
                     f"(and files the next engine called foreign: {foreign})",
             "value": lost + foreign, "unit": "writes",
             "baseline": {"name": "writes the engine claimed (surfacings recorded, plans verified)", "value": claims},
             "ratio": round((lost + foreign) / claims, 4) if claims else None, "target": "0"},
            {"name": "surfacings missed: simulated connections with no surfacing in the journal",
             "value": max(connections - recorded, 0), "unit": "surfacings",
             "baseline": {"name": "simulated connections", "value": connections},
             "ratio": round(max(connections - recorded, 0) / connections, 4) if connections else None,
             "target": "0"},
            {"name": f"snapshot time p95, {CLIENTS} clients polling and the watchdog ({len(busy)} snapshots, "
                     f"{sum(v != v for v in busy)} failed)",
             "value": round(p95(busy), 4), "unit": "s",
             "baseline": {"name": f"the same with the TUI alone ({len(quiet)} snapshots)", "value": round(p95(quiet), 4)},
             "ratio": round(p95(busy) / p95(quiet), 2) if quiet else None, "target": "< 1 s, none failed"},
            {"name": "the engine's peak memory (VmHWM)", "value": round(peak / 1024, 1), "unit": "MB",
             "baseline": {"name": "its memory after the quiet phase", "value": round(rss_quiet / 1024, 1)},
             "ratio": round(peak / rss_quiet, 2) if rss_quiet else None, "target": "<= 1.5"},
        ]}


def main() -> None:
    p = arguments(__doc__)
    p.add_argument("--hours", type=float, default=24.0, help="simulated hours (default 24)")
    p.add_argument("--speedup", type=float, default=960.0, help="simulated time per wall time (default 960)")
    args = p.parse_args()
    result = run(args.hours, args.speedup)
    show(result["figures"], args.json, document=result)


if __name__ == "__main__":
    main()
