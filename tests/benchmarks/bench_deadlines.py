"""Deadlines on the wire, timed: the wall-clock figures the tests record but never assert.

The tests below prove that a black-holed dockserver call gives up, that the engine answers and stops
while a link hangs, that every step of a faulted cycle returns; how long each took is a figure, written
when $GENIOS_TIMINGS names a file (the `timings` fixture in tests/conftest.py). This script runs them
once in one pytest process (a real sshd each, tests/sshd.py) and prints each figure beside its baseline,
measured in the same run where there is one (the healthy glider's cycle, the call a reuse follows) and
the configured deadline where the figure is bounded by it. Targets: the deadlines the tests once asserted
(an answer within 2 s over SFTP, each fault-matrix call within 3 s while six cells run at once, a call
on a broken session under 1 s).

    python tests/benchmarks/bench_deadlines.py [--json] [--all-faults]

Needs OpenSSH's sshd (Debian: openssh-server) and ../shared/data's real logs.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

TESTS = [
    "tests/engine/test_engine_over_ssh.py::test_a_black_holed_dockserver_holds_up_only_its_own_glider",
    "tests/engine/test_engine_over_ssh.py::test_closing_the_engine_on_a_dead_link_takes_one_deadline_at_most",
    "tests/dockserver/test_sftp_dockserver.py::"
    "test_a_black_holed_call_returns_at_its_deadline_and_the_connection_is_never_reused",
]
# The whole matrix takes minutes; by default the two faults whose calls wait longest for an answer.
MATRIX = "tests/engine/test_sftp_fault_matrix.py::test_every_step_of_a_cycle_rides_out"
SLOW_FAULTS = ("black-hole link", "2 KB/s link")


def run(all_faults: bool) -> tuple[list[dict], int]:
    tests = TESTS + ([MATRIX] if all_faults else [f"{MATRIX}[{f}]" for f in SLOW_FAULTS])
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "timings.jsonl"
        done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:xdist",
                               "--durations=0", *tests], cwd=REPO, env={**os.environ, "GENIOS_TIMINGS": str(out)},
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        rows = [json.loads(line) for line in out.read_text().splitlines()] if out.exists() else []
    if done.returncode != 0:
        print(done.stdout[-3000:], file=sys.stderr)
    figures = []
    for r in rows:
        base = r["baseline"]["value"]
        figures.append({"name": r["name"], "value": round(r["value"], 3), "unit": "s",
                        "baseline": {"name": r["baseline"]["name"], "value": round(base, 3)},
                        "ratio": round(r["value"] / base, 3) if base else None,
                        "target": f"<= {r['target']:g} s"})
    return figures, done.returncode


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true", help="print one JSON object with the figures")
    p.add_argument("--all-faults", action="store_true", help="the whole fault matrix (minutes), not two faults")
    args = p.parse_args()
    figures, code = run(args.all_faults)
    if args.json:
        print(json.dumps({"figures": figures}))
    else:
        for f in figures:
            mark = "ok " if f["value"] <= float(f["target"].split()[1]) else "OVER"
            print(f"{mark} {f['value']:7.2f} s  {f['name']}  (baseline {f['baseline']['value']:.2f} s: "
                  f"{f['baseline']['name']}; target {f['target']})")
    return code


if __name__ == "__main__":
    sys.exit(main())
