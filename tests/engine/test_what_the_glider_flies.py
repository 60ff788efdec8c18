"""What the glider flies, who sent it, and where the engine predicts it next: in the journal and in status."""
from __future__ import annotations

import json

from engine.cli import main
from engine.config import load_config
from engine.journal.store import Journal
from engine.run.status import engine_status, format_status


def run(site) -> int:
    return main(["engine", "run", "--once", "--config", str(site.config)])


def test_genios_plan_the_glider_takes_is_what_it_flies_and_the_next_fix_is_measured_against_it(site, real_logs):
    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0])
    assert run(site) == 0
    status = engine_status(load_config(site.config))
    g = status["gliders"][0]
    assert g["flying"]["source"] == "genios" and g["flying"]["plan_id"] == 1
    assert "flying: GENIoS plan #1: " in format_status(status) and "sent by GENIoS (plan #1, verified)" in \
        format_status(status)
    assert g["vehicle"]["learned"] is False and "as configured" in format_status(status)
    site.drop_log(real_logs[1])                          # 4.6 h later: measured against that prediction
    assert run(site) == 0
    j = Journal(site.state / "journal.sqlite", readonly=True)
    [first, second] = j.surfacings("unit_1033")
    assert second.predicted_lat is not None and second.predicted_from_plan == 1
    said = [json.loads(d["details"]) for d in j.decisions("unit_1033", "surfacing")][-1]
    assert said["flying"]["source"] == "genios" and said["miss_m"] > 0 and "speed_mps" in said
    j.close()


def test_without_genios_plan_the_glider_flies_toward_the_waypoint_it_reports(site, real_logs):
    site.write_config(mode="dry_run")                     # nothing is sent: the glider flies its own list
    site.drop_log(real_logs[0])
    assert run(site) == 0
    g = engine_status(load_config(site.config))["gliders"][0]
    assert g["flying"]["source"] == "c_wpt" and g["flying"]["waypoints"] == [[61.25, 2.75]]
    assert "its active waypoint (c_wpt) only" in g["flying"]["line"]
    site.drop_log(real_logs[1])
    assert run(site) == 0
    j = Journal(site.state / "journal.sqlite", readonly=True)
    _, second = j.surfacings("unit_1033")
    assert second.predicted_lat is not None and second.predicted_from_plan is None   # predicted all the same
    j.close()


# --- in simulation: gsim prints the real echo and SFMC block, and the engine reads them ---------------

def _simulated_mooring(tmp_path, mode: str, on_step=None, hours: float = 9.0):
    """The shipped Gray's Reef mooring flown `hours`: the simulated glider its model's exact twin, the engine
    forecasting its true ocean exactly (a miss is then the list or the model, not the forecast)."""
    import dataclasses

    from engine.gsim.glider import SimulatedGlider
    from engine.simulate.virtual import fly_on_the_virtual_clock, prepare
    from engine.run.loop import Engine
    from engine.utc import from_epoch_s
    from tests_paths import CONFIG_DIR

    config = load_config(CONFIG_DIR / "sim-grays-reef-mooring.yaml")
    truth = {s.name: s.flow for s in config.simulation.gliders}
    config = dataclasses.replace(config, simulation=config.simulation.twin(), gliders=tuple(
        dataclasses.replace(g, mode=mode, flow=truth[g.name]) for g in config.gliders))
    cfg = prepare(config, tmp_path)
    start = cfg.simulation.start_time_s
    glider = SimulatedGlider.from_config(cfg.simulation, cfg.gliders[0].name, tmp_path / "dockserver")
    now = [start]
    engine = Engine(cfg, clock=lambda: from_epoch_s(now[0])).open()
    try:
        fly_on_the_virtual_clock(engine, [glider], now, start, start + hours * 3600, cfg.poll_interval_s,
                                 on_step=None if on_step is None else (lambda t, e: on_step(t, glider)))
    finally:
        engine.close()
    return cfg, glider


def test_in_simulation_the_glider_echoes_genios_plan_and_the_engine_reads_it_as_genios(tmp_path):
    cfg, glider = _simulated_mooring(tmp_path, "autonomous")
    j = Journal(cfg.state_dir / "journal.sqlite", readonly=True)
    try:
        loaded = [json.loads(d["details"]) for d in j.decisions(glider.name, "goto loaded")]
        sent = [json.loads(d["details"]) for d in j.decisions(glider.name, "file sent")]
        plans = j.plans(glider.name)
        said = [json.loads(d["details"]) for d in j.decisions(glider.name, "surfacing")]
    finally:
        j.close()
    assert len(loaded) >= 2 and all(d["complete"] and d["file_name"] == "goto_l10.ma" for d in loaded)
    assert [s["archived_as"] for s in sent] == [e.detail.split(" -> archive/")[1] for e in glider.events
                                                if e.kind == "file_received"]
    # Each echo is the list of one of GENIoS's plans, and what the engine says the glider flies.
    for d in loaded:
        assert any(len(p.details["waypoints"]) == len(d["waypoints"]) and all(
            abs(a - w["lat"]) < 1e-5 and abs(b - w["lon"]) < 1e-5 for (a, b), w in zip(p.details["waypoints"],
                                                                                    d["waypoints"])) for p in plans)
    flown = [s["flying"] for s in said if s.get("flying")]
    assert flown and all(f["source"] == "echo" and f["sent_by"].startswith("sent by GENIoS (plan #") for f in flown[1:])


def test_in_simulation_a_pilots_own_upload_is_read_from_the_echo_and_predicted_right(tmp_path):
    """Dry run (GENIoS sends nothing); a pilot drops a goto file of their own at 1 h: the glider takes it at
    its next surfacing, and the engine says so and predicts the next fix with it, not with c_wpt."""
    from engine.slocum.goto import format_goto, make_goto

    pilot = make_goto([(31.36, -80.60), (31.42, -80.52), (31.30, -80.50)], num_legs_to_run=-1, initial_wpt=1,
                      list_when_wpt_dist_m=300)
    dropped = []

    def drop(t, glider):
        if not dropped and t >= glider.mission_start_s + 3600:
            (glider.tree.to_glider_dir / "goto_l10.ma").write_text(format_goto(pilot))
            dropped.append(t)

    cfg, glider = _simulated_mooring(tmp_path, "dry_run", on_step=drop, hours=13.0)
    status = engine_status(cfg)
    g = status["gliders"][0]
    j = Journal(cfg.state_dir / "journal.sqlite", readonly=True)
    try:
        rows = j.surfacings(glider.name)
        said = {json.loads(d["details"])["surfacing_id"]: json.loads(d["details"])
                for d in j.decisions(glider.name, "surfacing")}
    finally:
        j.close()
    took = [e for e in glider.events if e.kind == "goto_loaded"]
    assert dropped and len(took) == 1
    # The surfacing after the one that took the file was predicted with the pilot's list.
    after = [r for r in rows if r.fix_time.timestamp() > took[0].time_s]
    assert after, "the glider surfaced again after taking the pilot's file"
    flew = said[after[0].id]["flying"]
    assert flew["source"] == "echo" and flew["index"] == 1 and flew["list_when_wpt_dist_m"] == 300
    assert "sent by the dockserver, not by GENIoS" in flew["sent_by"]
    assert said[after[0].id]["miss_m"] < 150          # the twin, flying the list the engine predicted with
    assert g["flying"]["source"] in ("echo", "continued")
    assert "sent by the dockserver, not by GENIoS" in format_status(status)


def test_in_a_steady_current_the_twin_is_learned_as_it_is_and_predicted_within_metres(tmp_path):
    """A steady 0.2 m/s across the track and 12 min at the surface: the drift there is the flow's, not the
    glider's, so the learned vehicle is the twin's own (its speed, no heading bias) and the predictions made
    with it stay within metres. (Counting the surface drift as through-water motion, the twin's learned
    heading was 1.2 deg off and its predictions missed by 160-170 m, against 5-14 m before it learned.)"""
    import yaml

    from engine.simulate.virtual import simulate
    from tests_paths import CONFIG_DIR

    raw = yaml.safe_load((CONFIG_DIR / "bench-eddy.yaml").read_text())
    steady = {"type": "uniform", "u": 0.0, "v": 0.2}
    g, sim = raw["gliders"][0], raw["simulation"]["gliders"][0]
    g.update(flow=steady, dockserver={"path": str(tmp_path / "ds")})
    g["mission"]["planner"] = "track"
    sim["flow"] = steady
    raw["state_dir"] = str(tmp_path / "state")
    path = tmp_path / "steady.yaml"
    path.write_text(yaml.safe_dump(raw))
    run = simulate(load_config(path), 34, tmp_path / "run")[0]
    j = Journal(tmp_path / "run" / "state" / "journal.sqlite", readonly=True)
    try:
        learned = j.get_state(run.name, "vehicle", None)
    finally:
        j.close()
    assert learned["learned"] and learned["dives"] >= 3
    # its speed to the time it is underwater, which the learner reads off the last dialog (to a minute or two)
    assert abs(learned["heading_bias_deg"]) < 0.5 and abs(learned["speed_mps"] - 0.3) < 0.006
    misses = [s["prediction_error_m"] for s in run.to_json()["surfacings"] if s["prediction_error_m"] is not None]
    assert len(misses) >= 6 and max(misses[-3:]) < 50.0, misses
