"""The recorded snapshot the screen tests draw from has the shape the engine sends today."""
from __future__ import annotations

from datetime import datetime, timezone

from engine.config import load_config
from engine.control.snapshot import build_snapshot
from engine.run.loop import Engine
from tests.tui.conftest import recorded_snapshot


def shape(value):
    """The keys of every object, recursively (lists by their first element): the format, not the data."""
    if isinstance(value, dict):
        return {k: shape(v) for k, v in value.items()}
    if isinstance(value, list):
        return [shape(value[0])] if value and isinstance(value[0], (dict, list)) else []
    return None


def same_keys(a, b, where="snapshot") -> list[str]:
    if isinstance(a, dict) and isinstance(b, dict):
        out = [f"{where}: {sorted(set(a) ^ set(b))}"] if set(a) != set(b) else []
        for k in set(a) & set(b):
            out += same_keys(a[k], b[k], f"{where}.{k}")
        return out
    if isinstance(a, list) and isinstance(b, list) and a and b:
        return same_keys(a[0], b[0], f"{where}[0]")
    return []


def test_the_recording_has_the_shape_of_a_snapshot_built_now(site, real_logs):
    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0])
    site.drop_log(real_logs[1])
    engine = Engine(load_config(site.config)).open()
    try:
        engine.run_once()
        live = build_snapshot(engine.config, now=datetime.now(timezone.utc), last_event_id=engine.last_event_id)
    finally:
        engine.close()
    g = live["gliders"][0]
    assert g["surfacings"] and g["plan"] and g["flow_estimates"] and g["surfacing"] and g["previous_goto"] is None
    assert same_keys(shape(live), shape(recorded_snapshot())) == []
