"""What every benchmark shares: `--json`, and its figures printed as JSON or one line each."""
from __future__ import annotations

import argparse
import json


def arguments(doc: str) -> argparse.ArgumentParser:
    """A benchmark's parser (described by its docstring's first line), with --json."""
    p = argparse.ArgumentParser(description=doc.strip().splitlines()[0])
    p.add_argument("--json", action="store_true", help="print one JSON object with the figures")
    return p


def figure(name: str, value: float, unit: str, baseline: str, base: float, target: str, *, digits: int = 4,
           ratio: float | None = None) -> dict:
    """One figure beside its baseline measured in the same run; `ratio` defaults to baseline / value."""
    return {"name": name, "value": round(value, digits), "unit": unit,
            "baseline": {"name": baseline, "value": round(base, digits)},
            "ratio": round(base / value if ratio is None else ratio, 1), "target": target}


def show(figures: list[dict], as_json: bool, *, text: str | None = None, document: dict | None = None) -> None:
    """`{"figures": [...]}` (or the whole `document`) with --json; else `text`, or each figure beside its baseline."""
    if as_json:
        print(json.dumps(document if document is not None else {"figures": figures}))
    elif text is not None:
        print(text)
    else:
        for f in figures:
            print(f"{f['name']}: {f['value']} {f['unit']} (baseline {f['baseline']['name']}: "
                  f"{f['baseline']['value']}; ratio {f['ratio']}; target {f['target']})")
