"""How fast the dialog-log parser reads the real 20 KB SFMC logs, and that it stays linear.

Figures, each beside a baseline measured in the same run:
- one-shot parse of each real log (target < 5 ms), baseline: only decoding and
  splitting the bytes into lines, the floor any line parser pays;
- a 50x longer log (the real one repeated), baseline: 50 x the single parse;
  ratio near 1 means linear (target <= 1.5);
- following the growing log in 256-byte appends as the engine does, baseline:
  re-parsing the whole file after each append (what incremental parsing avoids).

    python tests/benchmarks/bench_dialog_parser.py [--json]
"""
from __future__ import annotations

import os
import re
import sys
import timeit
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

from engine.slocum.dialog import DialogParser, parse_log_bytes  # noqa: E402
from tests.benchmarks.figures import arguments, show  # noqa: E402

LOGS = Path(os.environ.get("GENIOS_SHARED_DATA", REPO.parent / "shared" / "data")) / "slocum" / "dialog_logs"


def best_s(fn, number: int) -> float:
    return min(timeit.repeat(fn, number=number, repeat=5)) / number


def split_only(data: bytes) -> list[str]:
    return re.split(r"\r\n|\r|\n", data.decode("utf-8", "replace"))


def follow(data: bytes, step: int) -> None:
    parser = DialogParser("x.log")
    for k in range(0, len(data), step):
        parser.feed(data[k:k + step])
    parser.finish()


def reparse_each_time(data: bytes, step: int) -> None:
    for k in range(step, len(data) + step, step):
        parse_log_bytes(data[:k], "x.log")


def main() -> int:
    args = arguments(__doc__).parse_args()
    paths = sorted(LOGS.glob("*.log"))
    if not paths:
        print(f"no real dialog logs in {LOGS}; set GENIOS_SHARED_DATA", file=sys.stderr)
        return 2

    figures = []
    for path in paths:
        data = path.read_bytes()
        value, base = best_s(lambda: parse_log_bytes(data, path.name), 50), best_s(lambda: split_only(data), 50)
        figures.append({
            "name": f"one-shot parse of {path.name} ({len(data)} bytes)",
            "value": round(value * 1e3, 3), "unit": "ms",
            "baseline": {"name": "decode and split into lines only", "value": round(base * 1e3, 3)},
            "ratio": round(value / base, 2), "target": "< 5 ms"})

    data = paths[0].read_bytes()
    long = data * 50
    single = best_s(lambda: parse_log_bytes(data, "x.log"), 20)
    value = best_s(lambda: parse_log_bytes(long, "x.log"), 2)
    figures.append({
        "name": f"parse of the first log repeated 50 times ({len(long)} bytes)",
        "value": round(value * 1e3, 2), "unit": "ms",
        "baseline": {"name": "50 x one parse of the single log", "value": round(50 * single * 1e3, 2)},
        "ratio": round(value / (50 * single), 2), "target": "ratio <= 1.5 (linear)"})

    value = best_s(lambda: follow(data, 256), 5)
    base = best_s(lambda: reparse_each_time(data, 256), 1)
    figures.append({
        "name": "following the first log in 256-byte appends (incremental feed)",
        "value": round(value * 1e3, 2), "unit": "ms",
        "baseline": {"name": "re-parsing the whole file after each append", "value": round(base * 1e3, 2)},
        "ratio": round(value / base, 3), "target": "ratio << 1"})

    show(figures, args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
