"""`genios report`: the mission's figures, Google Earth KML and CSV, written from the journal."""
from __future__ import annotations

from pathlib import Path

from engine.commands.common import add_config_args, load
from engine.errors import UsageError

JOURNAL = "journal.sqlite"


def register(sub) -> None:
    p = sub.add_parser(
        "report", help="write track/flow/offset figures, a Google Earth KML and CSV tables from the journal",
        description="Reads the journal (read-only: an engine may be running) and writes track.png, flow.png, "
                    "offsets.png, track.kml, surfacings.csv and flow.csv for one glider into --out.")
    add_config_args(p)
    p.add_argument("--out", required=True, metavar="DIR", help="the folder to write into (made if missing)")
    p.set_defaults(func=run_report)
    p.epilog = ("--state-dir may also be a folder kept by `genios simulate --state-dir`: its journal is in "
                "its state/ subfolder.")


def journal_path(config, state_dir: str | None) -> Path:
    """The configured journal, or the one a `genios simulate --state-dir DIR` run kept in DIR/state."""
    from engine.journal.store import ID_MARKER

    path = config.journal_path
    # Only where this folder never held a journal itself: a journal gone missing is reported, never swapped.
    if state_dir and not path.exists() and not (path.parent / ID_MARKER).exists():
        kept = Path(state_dir) / "state" / JOURNAL
        if kept.exists():
            return kept
    return path


def run_report(args) -> int:
    from engine.report.data import ReportError
    from engine.report.write import write_report
    from engine.report.progress import TerminalProgress

    config = load(args)
    glider = config.glider(args.glider)
    bar = TerminalProgress("genios report")
    try:
        written = write_report(journal_path(config, args.state_dir), config, glider, args.out, progress=bar)
    except ReportError as exc:
        raise UsageError(str(exc)) from None
    finally:
        bar.close()
    for path in written:
        print(path)
    return 0
