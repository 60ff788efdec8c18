"""A simulation flown live beside the engine: its own dockserver tree, its clock, a restart after the last."""
from __future__ import annotations

import threading
from datetime import timedelta

from engine.config import load_config
from engine.journal.heartbeat import health_path, write_health
from engine.run.loop import Engine
from engine.simulate.live import REDEPLOY_GAP_S, LiveSimulation
from engine.utc import utc_iso
from tests.tests_paths import REPO_ROOT

MOORING = REPO_ROOT / "config" / "sim-grays-reef-mooring.yaml"


def test_the_simulated_world_lives_in_the_state_folder_and_the_engine_runs_on_its_clock(tmp_path):
    config = load_config(MOORING, state_dir=tmp_path)
    live = LiveSimulation(config)
    assert live.config.gliders[0].dockserver.path == tmp_path / "dockserver"
    assert live.speedup == 240 and live.started_at == config.simulation.start_time
    assert abs((live.now() - config.simulation.start_time).total_seconds()) < 240 * 5


def test_a_restart_redeploys_after_the_last_cycle_recorded(tmp_path):
    config = load_config(MOORING, state_dir=tmp_path)
    last = config.simulation.start_time + timedelta(hours=30)
    write_health(health_path(tmp_path, "usf-sam"), {"glider": "usf-sam", "time": utc_iso(last)})
    live = LiveSimulation(config)
    assert live.started_at == last + timedelta(seconds=REDEPLOY_GAP_S)


def test_the_live_glider_calls_in_and_the_engine_records_it(tmp_path):
    live = LiveSimulation(load_config(MOORING, state_dir=tmp_path))
    engine = Engine(live.config, clock=live.now).open()
    surfaced = threading.Event()
    engine.add_sink(lambda e: surfaced.set() if e.what == "surfacing" else None)
    stop = threading.Event()
    thread = threading.Thread(target=engine.run, args=(stop,), daemon=True)
    try:
        live.start(engine, stop)
        thread.start()
        assert surfaced.wait(30)        # the glider starts with a surfacing; the engine is asked to poll
        assert list((tmp_path / "dockserver" / "usf-sam" / "logs").glob("usf-sam_2023031*.log"))
    finally:
        stop.set()
        thread.join(30)
        live.join()
        engine.close()
