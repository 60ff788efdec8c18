"""The dockserver behind SFMC's web API, against the stand-in API (tests/sfmc_server.py) on 127.0.0.1.

1. Log byte to verified upload, beside the other backends in the same run. A warm engine
   (signed in, one idle cycle done on an empty log of unit_1033) sees the first dialog of
   the real log appended on the dockserver; seconds from the append to the goto file in
   to-glider, downloaded back and `verified` in the journal (median of fresh trees), for
   SFMC, for a local folder and for SFTP through a real sshd (when OpenSSH is installed).
   Then the running engine (`Engine.run`, poll_interval_s 2) with the byte written at a
   random moment between polls; target: within the poll interval plus 2 s.

2. What an idle poll costs SFMC: requests per idle engine cycle (21 logs already read, a
   verified plan waiting in to-glider), counted by the stand-in, by kind; target:
   listing requests only, no download. Baseline: a poller that lists logs/ and downloads
   every log each poll (what a copy-the-folder tool does through the API).

3. One glider's trouble and another's cycle: two gliders on one SFMC, unit_1033 idle and
   `storm`. The median of unit_1033's cycle times (each cycle timed inside the running
   engine) while `storm` is healthy, while every request of `storm`'s gets 429, and while
   `storm`'s requests get no answer at all (an outage). Target: at most 10 % longer.

    python tests/benchmarks/bench_sfmc.py [--json]
"""
from __future__ import annotations

import logging
import os
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_engine import FOLDERS, GLIDER, dialog_source, make_site, running_trial, warm_trial  # noqa: E402
from engine.config import load_config  # noqa: E402
from engine.run.loop import Engine  # noqa: E402
from tests.benchmarks.figures import arguments, show  # noqa: E402
from tests.sfmc_server import StandIn  # noqa: E402

WARM_TRIALS = int(os.environ.get("BENCH_SFMC_WARM", "4"))
RUNNING_TRIALS = 3
RUNNING_POLL_S = 2.0
CYCLE_TARGET_S = 2.0
PHASE_S = float(os.environ.get("BENCH_SFMC_PHASE_S", "8"))
OLD_LOGS = 20
STORM = "storm"


def say(*parts) -> None:
    print(*parts, file=sys.stderr, flush=True)


class Backends:
    """The three ways to a dockserver tree at `<root>/ds`, each as a config mapping."""

    def __init__(self, work: Path):
        self.work = work
        self.sfmc = StandIn(work / "sfmc-root")      # serves whatever tree `serve()` points it at
        os.environ["SFMC_CLIENT_ID"], os.environ["SFMC_SECRET"] = self.sfmc.client_id, self.sfmc.secret
        self.sshd = None
        try:
            from tests.sshd import Sshd, missing_reason

            reason = missing_reason()
            if reason is None:
                self.sshd = Sshd(work / "sshd").start()
            else:
                say(f"bench_sfmc: {reason}: no SFTP figure")
        except Exception as exc:  # noqa: BLE001 - the SFTP figure is a comparison, not this benchmark's
            say(f"bench_sfmc: no SFTP figure ({exc})")

    def config(self, kind: str, root: Path) -> dict:
        if kind == "local":
            return {"path": str(root / "ds")}
        if kind == "sftp":
            return {"path": str(root / "ds"), "ssh": self.sshd.settings(timeout_s=15)}
        return {"sfmc": {"url": self.sfmc.url, "client_id_env": "SFMC_CLIENT_ID", "secret_env": "SFMC_SECRET",
                         "timeout_s": 5}}

    def kinds(self) -> list[str]:
        return ["sfmc", "local"] + (["sftp"] if self.sshd is not None else [])

    def stop(self) -> None:
        self.sfmc.stop()
        if self.sshd is not None:
            self.sshd.stop()


def sfmc_tree(backends: Backends, root: Path) -> None:
    """Point the stand-in at this trial's tree: its root is a link (the stand-in reads it per request)."""
    link = backends.sfmc.root
    tmp = link.with_name(link.name + ".new")
    if tmp.is_symlink() or tmp.exists():
        tmp.unlink()
    tmp.symlink_to(root / "ds", target_is_directory=True)
    if link.is_dir() and not link.is_symlink():
        link.rmdir()
    os.replace(tmp, link)


def fresh(kind: str, backends: Backends, root: Path, poll_interval_s: float = 1.0, gliders=(GLIDER,)) -> Path:
    from engine.dockserver import sfmc, sfmc_api

    config = make_site(root, backends.config(kind, root), poll_interval_s, gliders,
                       FOLDERS + ("to-science", "configuration"))
    if kind == "sfmc":
        sfmc_tree(backends, root)
        sfmc._BACKOFFS.clear()
        sfmc._FOLDERS.clear()        # a fresh tree behind the same URL
        sfmc_api.RATE_LIMITS._until.clear()
    return config


# --- 1. log byte to verified upload ------------------------------------------------------

def measure_latency(work: Path, backends: Backends) -> tuple[list[dict], str]:
    name, chunk, source = dialog_source()
    medians = {}
    for kind in backends.kinds():
        say(f"bench_sfmc: log byte -> verified upload, {kind} ({WARM_TRIALS} warm trials)")
        medians[kind] = statistics.median(
            warm_trial(fresh(kind, backends, root), root, name, chunk, f"bench_sfmc: {kind}")[0]
            for root in (work / f"warm-{kind}{i}" for i in range(WARM_TRIALS)))
    say(f"bench_sfmc: the running engine through SFMC ({RUNNING_TRIALS} trials)")
    running = [running_trial(fresh("sfmc", backends, root, RUNNING_POLL_S), root, name, chunk, RUNNING_POLL_S,
                             "bench_sfmc: sfmc")
               for root in (work / f"run{i}" for i in range(RUNNING_TRIALS))]
    figures = []
    for kind in [k for k in medians if k != "sfmc"]:
        figures.append({
            "name": "sfmc: log byte to verified upload, the cycle that finds it (warm engine, median)",
            "value": round(medians["sfmc"], 4), "unit": "s",
            "baseline": {"name": f"the same through the {kind} backend (median, same run)",
                         "value": round(medians[kind], 4)},
            "ratio": round(medians["sfmc"] / medians[kind], 2), "target": f"<= {CYCLE_TARGET_S:g} s"})
    worst = max(running)
    figures.append({
        "name": f"sfmc: log byte to verified upload, running engine polling every {RUNNING_POLL_S:g} s "
                f"(worst of {RUNNING_TRIALS}, byte written at a random moment)",
        "value": round(worst, 3), "unit": "s",
        "baseline": {"name": "the cycle that finds it (warm engine, median)", "value": round(medians["sfmc"], 4)},
        "ratio": round(worst / medians["sfmc"], 2),
        "target": f"<= poll interval + {CYCLE_TARGET_S:g} s = {RUNNING_POLL_S + CYCLE_TARGET_S:g} s"})
    text = (f"log byte -> verified upload (warm engine, median of {WARM_TRIALS}; from {source}):\n" +
            "\n".join(f"  {k:<6} {v * 1000:7.0f} ms" for k, v in medians.items()) +
            f"\n  running engine through SFMC (poll {RUNNING_POLL_S:g} s): "
            f"{', '.join(f'{r:.2f}' for r in running)} s; target <= {RUNNING_POLL_S + CYCLE_TARGET_S:g} s: "
            f"{'met' if worst <= RUNNING_POLL_S + CYCLE_TARGET_S else 'NOT met'}")
    return figures, text


# --- 2. an idle poll -----------------------------------------------------------------------

def measure_idle(work: Path, backends: Backends) -> tuple[list[dict], str]:
    from tests.relive import relive_bytes, relive_name
    from datetime import timedelta

    name, chunk, _ = dialog_source()
    root = work / "idle"
    config = fresh("sfmc", backends, root)
    logs = root / "ds" / GLIDER / "logs"
    for i in range(OLD_LOGS):
        back = timedelta(hours=-4 * (i + 1))
        path = logs / relive_name(name, back)
        path.write_bytes(relive_bytes(chunk, back))
        t = time.time() + back.total_seconds()
        os.utime(path, (t, t))
    (logs / name).write_bytes(chunk)
    engine = Engine(load_config(config)).open()
    server = backends.sfmc
    try:
        [first] = engine.run_once()
        if first.error or not first.uploads:
            raise SystemExit(f"bench_sfmc: the first cycle did not upload: {first.error}")
        for _ in range(2):
            time.sleep(2.1)         # small files' listed times are whole seconds: vouched for a moment later
            engine.run_once()
        cycles = 5
        before = server.stats()
        for _ in range(cycles):
            [r] = engine.run_once()
            if r.error:
                raise SystemExit(f"bench_sfmc: an idle cycle failed: {r.error}")
        after = server.stats()
    finally:
        engine.close()
    spent = {k.split(" ", 1)[1]: after[k] - before.get(k, 0) for k in after
             if k.startswith(GLIDER + " ") and after[k] != before.get(k, 0)}
    per_cycle = sum(spent.values()) / cycles
    listings = spent.get("GET glider-folder-file-listing", 0) / cycles
    pages = -(-(OLD_LOGS + 1) // 20)
    naive = pages + OLD_LOGS + 1
    figures = [{
        "name": f"sfmc: requests per idle engine cycle ({OLD_LOGS + 1} logs read, a verified plan in to-glider)",
        "value": per_cycle, "unit": "requests",
        "baseline": {"name": "listing logs/ and downloading every log each poll", "value": naive},
        "ratio": round(naive / per_cycle, 1), "target": "listing requests only, no download"}]
    only_listings = set(spent) == {"GET glider-folder-file-listing"}
    text = (f"an idle cycle through SFMC: {per_cycle:g} requests ({listings:g} listings; by kind over {cycles} "
            f"cycles: {spent}); baseline list + download every log: {naive}; target listings only: "
            f"{'met' if only_listings else 'NOT met'}")
    return figures, text


# --- 3. one glider's trouble, another glider's cycle -----------------------------------------

def measure_interference(work: Path, backends: Backends) -> tuple[list[dict], str]:
    name, chunk, _ = dialog_source()
    root = work / "two"
    config = fresh("sfmc", backends, root, 1.0, gliders=(GLIDER, STORM))
    (root / "ds" / GLIDER / "logs" / name).write_bytes(chunk)
    engine = Engine(load_config(config)).open()
    server = backends.sfmc
    times: list[float] = []
    make_glider = engine._glider_cycle

    def glider_cycle(cfg, journal):
        """The running engine's workers build their gliders here: unit_1033's cycles are timed."""
        g = make_glider(cfg, journal)
        if cfg.name == GLIDER:
            real_cycle = g.cycle

            def timed():
                t0 = time.perf_counter()
                try:
                    return real_cycle()
                finally:
                    times.append(time.perf_counter() - t0)

            g.cycle = timed
        return g

    engine._glider_cycle = glider_cycle
    stop = threading.Event()
    runner = threading.Thread(target=engine.run, args=(stop,), daemon=True)
    runner.start()
    phases = {}
    try:
        time.sleep(4.0)     # the upload and the first polls out of the way
        for phase, faults in (("healthy", []),
                              ("429 storm", [{"kind": "429", "glider": STORM, "count": -1, "retry_ms": 300}]),
                              ("outage", [{"kind": "freeze", "glider": STORM, "count": -1, "delay_s": 30}]),
                              ("healthy again", [])):
            server.control(faults=faults)
            say(f"bench_sfmc: unit_1033's cycles while {STORM} is {phase} ({PHASE_S:g} s)")
            time.sleep(1.0)
            start = len(times)
            time.sleep(PHASE_S)
            phases[phase] = list(times[start:])
    finally:
        server.control(faults=[])
        stop.set()
        runner.join(60)
        engine.close()
    base = statistics.median(phases["healthy"] + phases["healthy again"])
    figures, lines = [], []
    for phase in ("429 storm", "outage"):
        value = statistics.median(phases[phase])
        figures.append({
            "name": f"sfmc: unit_1033's cycle (median) while another glider's SFMC requests meet "
                    f"{'a 429 storm' if phase == '429 storm' else 'an outage (no answer)'}",
            "value": round(value, 4), "unit": "s",
            "baseline": {"name": "the same while the other glider is healthy (median, same run)",
                         "value": round(base, 4)},
            "ratio": round(value / base, 3), "target": "ratio <= 1.10"})
        lines.append(f"  {phase:<10} median {value * 1000:6.1f} ms over {len(phases[phase])} cycles: ratio "
                     f"{value / base:.3f} ({'met' if value / base <= 1.10 else 'NOT met'})")
    text = (f"unit_1033's cycle while {STORM} is in trouble (healthy: median {base * 1000:.1f} ms over "
            f"{len(phases['healthy']) + len(phases['healthy again'])} cycles):\n" + "\n".join(lines))
    return figures, text


def main() -> int:
    args = arguments(__doc__).parse_args()
    logging.getLogger("genios").setLevel(logging.CRITICAL)    # the storm glider's outage, said once each way
    with tempfile.TemporaryDirectory(prefix="bench_sfmc_") as tmp:
        work = Path(tmp)
        backends = Backends(work)
        try:
            latency, latency_text = measure_latency(work, backends)
            idle, idle_text = measure_idle(work, backends)
            two, two_text = measure_interference(work, backends)
        finally:
            backends.stop()
    show(latency + idle + two, args.json, text="\n".join((latency_text, idle_text, two_text)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
