"""write_report: every report file for one glider, from the journal. The one entry point.

`genios report`, the engine's background refresher (engine.report.live) and the TUI's
export key all call it. It opens the journal read-only, so it may run beside a live
engine. matplotlib is imported on the first call, not before.
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable

from engine.config import GeniosConfig, GliderConfig
from engine.report.data import ReportError, read_mission
from engine.report.files import remove_leftovers

# The files, in the order they are written.
TRACK_PNG, FLOW_PNG, OFFSETS_PNG, TRACK_KML, SURFACINGS_CSV, FLOW_CSV = OUTPUTS = (
    "track.png", "flow.png", "offsets.png", "track.kml", "surfacings.csv", "flow.csv")

# progress(done, total, what): called before each step ("reading the journal", "track.png", ...)
# and once more with done == total when everything is written.
Progress = Callable[[int, int, str], None]


def write_report(journal_path: Path | str, config: GeniosConfig, glider: str | GliderConfig | None,
                 out_dir: Path | str, progress: Progress | None = None) -> list[Path]:
    """Write the six report files for `glider` (a name; None: the only glider) into `out_dir`.

    Returns the paths written. JournalError when the journal is missing or not ours,
    ReportError when it holds nothing of this glider or out_dir cannot be made,
    ConfigError for an unknown glider: each one line.
    """
    gcfg = glider if isinstance(glider, GliderConfig) else config.glider(glider)
    out = Path(out_dir)
    total = len(OUTPUTS) + 1
    say = progress or (lambda done, total, what: None)
    say(0, total, "reading the journal")
    mission = read_mission(journal_path, gcfg)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ReportError(f"cannot make the report folder {out}: {exc.strerror or exc}") from None
    if not out.is_dir():
        raise ReportError(f"the report folder {out} is not a folder")
    remove_leftovers(out)

    # Only now the drawing stack: nothing to draw or nowhere to put it is said without waiting for it.
    from engine.report import csv_tables, kml
    from engine.report.flow_figure import draw_flow
    from engine.report.offsets_figure import draw_offsets
    from engine.report.track_figure import draw_track

    writers = (
        (TRACK_PNG, draw_track), (FLOW_PNG, draw_flow), (OFFSETS_PNG, draw_offsets),
        (TRACK_KML, kml.write_kml), (SURFACINGS_CSV, csv_tables.write_surfacings_csv),
        (FLOW_CSV, csv_tables.write_flow_csv),
    )
    written = []
    for done, (name, write) in enumerate(writers, start=1):
        say(done, total, name)
        try:
            written.append(write(mission, out / name))
        except OSError as exc:
            raise ReportError(f"cannot write {out / name}: {exc.strerror or exc}") from None
    say(total, total, "done")
    return written
