"""Pictures for pilots, from the journal: track, flow and offset figures, Google Earth KML, CSV.

    from engine.report.write import write_report
    write_report(journal_path, config, glider, out_dir, progress=None) -> list[Path]

writes, for one glider:

- track.png: fixes, predicted tracks, waypoints sent, targets, areas, currents (track_figure)
- flow.png: the flow comparison, along- and cross-shore, "now" and 12 h ahead (flow_figure)
- offsets.png: each surfacing against the position predicted for it (offsets_figure)
- track.kml: the same as Google Earth layers with time stamps, OGC KML 2.2 (kml)
- surfacings.csv and flow.csv: the numbers (csv_tables)

The journal is opened read-only (engine.report.data). Figures are drawn headless on
matplotlib's Agg canvas (engine.report.canvas); nothing here imports matplotlib until
a report is written. engine.report.live refreshes the report in a background process
after each surfacing while the engine flies.
"""
