"""The engine on a real glider: `genios replay` of sunfish's January-February 2022 (196 SFMC logs).

Figures, each beside its baseline from the same run (README, "Proven on a real glider"):

1. The engine's median and p90 miss of the next fix, predicted at the fix before with the
   list the glider really flew and the vehicle it learned, on the dive pairs of the replay
   (two consecutive fixes 2 to 14 h apart), against the best baseline B (the better of
   `straight` and `persistence`, engine.replay.baselines) and the persistence floor F. Target:
   at most F + 0.25 (B - F), three quarters of the gap a motion model can close.
2. The replay's wall time and peak memory for the 196 logs, against parsing them alone
   (`genios log parse`, the floor of any replay). Target: at most 60 s and 500 MB.

    python tests/benchmarks/bench_replay.py [--json]
"""
from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))    # run as a script (`make bench`), the repository is not on the path

from tests.benchmarks.figures import arguments, show  # noqa: E402
SHARED_DATA = Path(os.environ.get("GENIOS_SHARED_DATA", REPO.parent / "shared" / "data"))
LOGS = SHARED_DATA / "slocum" / "deployments" / "sunfish_2022_01-02"
CONFIG = REPO / "config" / "replay-sunfish.yaml"


def timed(args: list[str]) -> tuple[float, float, str]:
    """(wall s, peak memory MB of the child, stdout)."""
    t0 = time.perf_counter()
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    done = subprocess.run([sys.executable, "-m", "engine.cli", *args], capture_output=True, text=True, cwd=REPO,
                          timeout=600)
    if done.returncode != 0:
        raise SystemExit(f"genios {' '.join(args[:2])} failed: {done.stderr.strip()[-500:]}")
    peak = max(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, before) / 1024.0
    return time.perf_counter() - t0, peak, done.stdout


def figures() -> list[dict]:
    if not LOGS.is_dir():
        raise SystemExit(f"no real deployment at {LOGS}: set GENIOS_SHARED_DATA")
    logs = sorted(str(p) for p in LOGS.glob("*.log"))
    parse_s, parse_mb, _ = timed(["log", "parse", *logs, "--json"])
    wall_s, peak_mb, out = timed(["replay", "--config", str(CONFIG), "--logs", str(LOGS), "--json"])
    summary = json.loads(out)["summary"]
    base, floor = summary["baselines"], summary["baselines"]["floor"]
    out = []
    for q, key in (("median", "miss_median_m"), ("p90", "miss_p90_m")):
        best_name = min(("straight", "persistence"), key=lambda n: base[n][f"{q}_m"])
        b, f = base[best_name][f"{q}_m"], floor[f"{q}_m"]
        target = f + 0.25 * (b - f)
        out.append({"name": f"the engine's {q} miss of the next fix over {summary['dive_pairs']} dive pairs "
                            f"(floor F {f:.0f} m; the gap closed: {(b - summary[key]) / (b - f):.0%})",
                    "value": summary[key], "unit": "m",
                    "baseline": {"name": f"the best baseline B ({best_name})", "value": b},
                    "ratio": round(summary[key] / b, 3), "target": f"<= F + 0.25 (B - F) = {target:.0f} m"})
    out.append({"name": f"genios replay of the {len(logs)} logs (peak {peak_mb:.0f} MB)", "value": round(wall_s, 2),
                "unit": "s", "baseline": {"name": "genios log parse of the same logs", "value": round(parse_s, 2)},
                "ratio": round(wall_s / parse_s, 1), "target": "<= 60 s, <= 500 MB"})
    return out


def main() -> None:
    p = arguments(__doc__)
    args = p.parse_args()
    result = {"figures": figures()}
    show(result["figures"], args.json, document=result)


if __name__ == "__main__":
    main()
