"""The dockserver over SFTP, against a real OpenSSH server on 127.0.0.1 (tests/sshd.py).

1. Log byte to verified upload. A warm engine (connected, one idle cycle done on an
   empty log of unit_1033) sees the first dialog of the real log appended on the
   server. (a) The cycle that finds it: seconds from the append to the goto file in
   to-glider, read back over SFTP and `verified` in the journal (median of fresh
   trees); target <= 2 s (GENIoS took up to 30 s). (b) The running engine
   (`Engine.run`, poll_interval_s 2): the same, with the byte written at a random
   moment between polls; target: within the poll interval, then <= 2 s. Baseline,
   same run: a cold `genios engine run --once` process over SFTP (interpreter,
   connect, whole log, plan, upload), what a cron-style handler would pay.

2. Bytes per idle poll, counted on the wire by a TCP relay (tests/tcp_relay.py: SSH
   framing included, TCP/IP headers not), with 1 MB and 100 MB of logs (20 and 2000
   logs of 50 kB, the real log repeated) already read and a verified plan waiting in to-glider:
   the watcher's poll of logs/ and the engine's whole idle cycle (its claim, logs/,
   to-glider, archive/). Target: the same for both sizes, under 2 kB. Baseline, same
   run: downloading the logs whole, what a poller that copies the folder pays.

    python tests/benchmarks/bench_sftp.py [--json]

Needs OpenSSH's sshd (Debian: openssh-server); without it the script says so and
reports no figures. The log comes from ../shared/data (or $GENIOS_SHARED_DATA);
without it, one dialog written by the simulator's dialog writer.
"""
from __future__ import annotations

import logging
import os
import statistics
import sys
import tempfile
import time
from datetime import timedelta
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

import bench_engine  # noqa: E402
from bench_engine import GLIDER, cold_trial, dialog_source, running_trial, warm_trial  # noqa: E402
from engine.config import load_config  # noqa: E402
from engine.dockserver.listing import SETTLE_S  # noqa: E402
from engine.dockserver.watch import LogWatcher  # noqa: E402
from engine.run.loop import Engine, dockserver_for  # noqa: E402
from tests.relive import relive_bytes, relive_name  # noqa: E402
from tests.sshd import Sshd, missing_reason  # noqa: E402
from tests.benchmarks.figures import arguments, show  # noqa: E402
from tests.tcp_relay import Relay  # noqa: E402

CYCLE_TARGET_S = 2.0
IDLE_TARGET_BYTES = 2000
WARM_TRIALS = 10
RUNNING_TRIALS = 5
COLD_TRIALS = 3
RUNNING_POLL_S = 2.0
LOG_BYTES = 50_000          # a real dialog log is 20 kB; a connection that moves files, more
SIZES_MB = tuple(int(x) for x in os.environ.get("BENCH_SFTP_SIZES_MB", "1,100").split(","))


def say(*parts) -> None:
    print(*parts, file=sys.stderr, flush=True)


class Server:
    """One sshd and a counting relay in front of it."""

    def __init__(self, root: Path):
        self.sshd = Sshd(root / "sshd").start()
        self.relay = Relay(self.sshd.port)
        self.sshd.pin_host_key(self.relay.port)

    def stop(self) -> None:
        self.relay.stop()
        self.sshd.stop()


def make_site(root: Path, server: Server, poll_interval_s: float = 1.0) -> Path:
    """bench_engine's unit_1033 tree, reached over SFTP through the counting relay."""
    return bench_engine.make_site(root, {"path": str(root / "ds"),
                                         "ssh": server.sshd.settings(port=server.relay.port, timeout_s=15)},
                                  poll_interval_s)


# --- 1. log byte to verified upload ------------------------------------------------------

def measure_latency(work: Path, server: Server) -> tuple[list[dict], str]:
    name, chunk, source = dialog_source()   # its clock moved to now: the engine plans only from recent fixes
    say(f"bench_sftp: log byte -> verified upload over SFTP ({WARM_TRIALS} warm, {RUNNING_TRIALS} running, "
        f"{COLD_TRIALS} cold trials)")
    warm = [warm_trial(make_site(root, server), root, name, chunk, "bench_sftp")[0]
            for root in (work / f"warm{i}" for i in range(WARM_TRIALS))]
    running = [running_trial(make_site(root, server, RUNNING_POLL_S), root, name, chunk, RUNNING_POLL_S, "bench_sftp")
               for root in (work / f"run{i}" for i in range(RUNNING_TRIALS))]
    cold = [cold_trial(make_site(root, server), root, name, chunk, "bench_sftp")
            for root in (work / f"cold{i}" for i in range(COLD_TRIALS))]
    value, base = statistics.median(warm), statistics.median(cold)
    worst_running = max(running)
    figures = [
        {"name": "sftp: log byte to verified upload, the cycle that finds it (warm engine, median)",
         "value": round(value, 4), "unit": "s",
         "baseline": {"name": "cold `genios engine run --once` process over SFTP (median)", "value": round(base, 4)},
         "ratio": round(base / value, 2), "target": f"<= {CYCLE_TARGET_S:g} s"},
        {"name": f"sftp: log byte to verified upload, running engine polling every {RUNNING_POLL_S:g} s "
                 f"(worst of {RUNNING_TRIALS}, byte written at a random moment)",
         "value": round(worst_running, 3), "unit": "s",
         "baseline": {"name": "cold `genios engine run --once` process over SFTP (median)", "value": round(base, 4)},
         "ratio": round(base / worst_running, 2), "target": f"<= poll interval + {CYCLE_TARGET_S:g} s "
                                                              f"= {RUNNING_POLL_S + CYCLE_TARGET_S:g} s"},
    ]
    text = (f"log byte -> verified upload over SFTP: cycle that finds it median {value * 1000:.0f} ms "
            f"(min {min(warm) * 1000:.0f}, max {max(warm) * 1000:.0f} ms over {WARM_TRIALS} trees) "
            f"from {source}\n"
            f"  running engine (poll {RUNNING_POLL_S:g} s): "
            f"{', '.join(f'{r:.2f}' for r in running)} s (worst {worst_running:.2f} s); "
            f"target <= {RUNNING_POLL_S + CYCLE_TARGET_S:g} s: "
            f"{'met' if worst_running <= RUNNING_POLL_S + CYCLE_TARGET_S else 'NOT met'}\n"
            f"  baseline cold `genios engine run --once` over SFTP: median {base * 1000:.0f} ms "
            f"-> ratio {base / value:.1f}; target <= {CYCLE_TARGET_S:g} s: "
            f"{'met' if value <= CYCLE_TARGET_S else 'NOT met'}")
    return figures, text


# --- 2. bytes per idle poll ----------------------------------------------------------------

def fill_logs(logs: Path, total_mb: int, name: str, log_bytes: bytes) -> list[Path]:
    """`total_mb` of closed connections' logs before `name`'s, one surfacing every 4 hours, oldest first."""
    paths = []
    for i in range(total_mb * 1_000_000 // len(log_bytes)):
        back = timedelta(hours=-4 * (i + 1))
        path = logs / relive_name(name, back)
        path.write_bytes(relive_bytes(log_bytes, back))     # each its own surfacing, as in a deployment
        t = time.time() + back.total_seconds()
        os.utime(path, (t, t))
        paths.append(path)
    return paths


def settled(poll) -> None:
    """Poll until what was read is vouched for: SFTP mtimes are whole seconds (engine.dockserver.listing)."""
    for _ in range(3):
        poll()
        time.sleep(SETTLE_S)


def idle_cost(server: Server, poll) -> int:
    """Bytes on the wire for one idle `poll()`: the least of five (SSH flow control may add a window adjust)."""
    costs = []
    for _ in range(5):
        before = server.relay.counted()
        poll()
        costs.append(server.relay.counted() - before)
        time.sleep(0.05)
    return min(costs)


def measure_idle(work: Path, server: Server) -> tuple[list[dict], str]:
    from engine.dockserver.sftp import IDENTITY

    name, chunk, _ = dialog_source()
    log_bytes = (chunk * (LOG_BYTES // len(chunk) + 1))[:LOG_BYTES]
    figures, lines = [], []
    for mb in SIZES_MB:
        root = work / f"idle{mb:03d}"     # paths of one length: SSH pads packets to whole blocks
        config = make_site(root, server)
        logs = root / "ds" / GLIDER / "logs"
        old = fill_logs(logs, mb, name, log_bytes)
        (logs / name).write_bytes(chunk)    # the newest connection: a fix to plan from, a plan waiting
        say(f"bench_sftp: {mb} MB of logs ({len(old) + 1} files)")
        engine = Engine(load_config(config)).open()
        try:
            # An engine that has been running for weeks has read the old logs already (the journal says so).
            with engine.journal.transaction():
                for path in old:
                    engine.journal.record_log_file(GLIDER, path.name, IDENTITY, path.stat().st_size, complete=True)
            [first] = engine.run_once()
            if first.error or not first.uploads:
                raise SystemExit(f"bench_sftp: the first cycle over {mb} MB did not upload: {first.error}")
            settled(engine.run_once)
            cycle_bytes = idle_cost(server, engine.run_once)
            watcher = LogWatcher(engine.gliders[0].dockserver, skip=lambda f: True)
            settled(watcher.poll)
            poll_bytes = idle_cost(server, watcher.poll)
            ds = dockserver_for(engine.gliders[0].cfg)
            try:
                before = server.relay.counted()
                for f in ds.list_logs():
                    offset = 0
                    while offset < f.size:
                        offset += len(ds.read_log(f.name, offset)) or f.size
                whole = server.relay.counted() - before
            finally:
                ds.close()
        finally:
            engine.close()
        count = len(old) + 1
        for what, value in (("the watcher's poll of logs/", poll_bytes), ("the engine's whole idle cycle", cycle_bytes)):
            figures.append({
                "name": f"sftp: bytes per idle poll, {what}, {mb} MB of logs ({count} files)",
                "value": value, "unit": "bytes",
                "baseline": {"name": f"downloading the {mb} MB of logs whole", "value": whole},
                "ratio": round(whole / value, 1), "target": f"< {IDLE_TARGET_BYTES} bytes, the same for 1 and 100 MB",
            })
        lines.append(f"  {mb:>3} MB of logs ({count:>4} files): watcher poll {poll_bytes} B, engine idle cycle "
                     f"{cycle_bytes} B; baseline whole download {whole / 1e6:.1f} MB")
    polls = {f["value"] for f in figures if "watcher" in f["name"]}
    cycles = {f["value"] for f in figures if "engine" in f["name"]}
    ok = max(polls | cycles) < IDLE_TARGET_BYTES and len(polls) == 1 and len(cycles) == 1
    text = ("bytes per idle poll over SFTP (counted on the wire, SSH framing included):\n" + "\n".join(lines) +
            f"\n  target < {IDLE_TARGET_BYTES} B and the same for both sizes: {'met' if ok else 'NOT met'}")
    return figures, text


def main() -> int:
    args = arguments(__doc__).parse_args()
    logging.getLogger("genios").setLevel(logging.ERROR)   # 5000 old fixes rejected: said once each otherwise
    reason = missing_reason()
    if reason is not None:
        say(f"bench_sftp: {reason}: no figures")
        if args.json:
            show([], True)
        return 0
    with tempfile.TemporaryDirectory(prefix="bench_sftp_") as tmp:
        work = Path(tmp)
        server = Server(work)
        try:
            latency, latency_text = measure_latency(work, server)
            idle, idle_text = measure_idle(work, server)
        finally:
            server.stop()
    show(latency + idle, args.json, text=f"{latency_text}\n{idle_text}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
