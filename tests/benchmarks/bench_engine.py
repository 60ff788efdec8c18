"""How fast the engine answers a surfacing, and how fast it plans.

1. Log byte to verified upload (local dockserver backend). A running engine
   (opened, one idle cycle done on an empty log of unit_1033) sees the first
   surface dialog of the real log appended, through the line after its last
   sensor line; timed from the append until the `run_once()` whose cycle has
   the goto file in to-glider, read back and `verified` in the journal. Median
   over fresh trees. Baseline, same run: what a cron-style handler costs, a
   fresh `genios engine run --once` process on the same kind of tree
   (interpreter, imports, config, new journal, whole log, plan, upload).
   Target < 0.5 s.

2. Waypoint generation alone: `plan_genios` for a 24 h horizon with 4 h
   surfacings in the Gray's Reef tide + residual flow of
   config/sim-grays-reef-mooring.yaml (fix 31.40 N -80.87, target 31.3 -80.1333,
   usf-sam's model with current correction: the case `make run` flies;
   bench_waypoints.py times another fix in the flow spec's example field).
   Baseline, same run: the same plan with the path integrated the textbook way,
   one scalar RK4 step and four flow calls at a time (`integrator="stepwise"`,
   the same answer). Target < 0.5 s.

    python tests/benchmarks/bench_engine.py [--json] [--profile]

The log comes from ../shared/data (or $GENIOS_SHARED_DATA); without it, one
connection dialog for unit_1033 is written by the simulator's dialog writer.
"""
from __future__ import annotations

import cProfile
import dataclasses
import io
import os
import pstats
import random
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

import yaml  # noqa: E402

from engine.config import load_config  # noqa: E402
from engine.flow.spec import analytic_twin, flow_from_spec  # noqa: E402
from engine.run.loop import Engine  # noqa: E402
from engine.journal.store import Journal  # noqa: E402
from tests.benchmarks.figures import arguments, figure, show  # noqa: E402

SHARED_DATA = Path(os.environ.get("GENIOS_SHARED_DATA", REPO.parent / "shared" / "data"))
REAL_LOG = SHARED_DATA / "slocum" / "dialog_logs" / "unit_1033_20250126T072155_network_net_0.log"
GLIDER = "unit_1033"
# The box around unit_1033's Norwegian-trench deployment (as in tests/engine).
NORTH_SEA = [[60.5, 1.0], [62.5, 1.0], [62.5, 4.5], [60.5, 4.5]]
GRAYS_REEF = REPO / "config" / "sim-grays-reef-mooring.yaml"
GRAYS_REEF_FIX = (31.40, -80.87)
STATION_FIX = (31.301, -80.135)   # about 200 m from the mooring target
TARGET_S = 0.5

WARM_TRIALS = 20
COLD_TRIALS = 5
PLAN_RUNS = 15
STEPWISE_RUNS = 3


# --- the first dialog -------------------------------------------------------------------

def first_dialog(data: bytes) -> bytes:
    """The log up to and including the line after the first block of sensor lines."""
    lines = data.splitlines(keepends=True)
    seen_sensor = False
    for i, line in enumerate(lines):
        if line.lstrip().startswith(b"sensor:"):
            seen_sensor = True
        elif seen_sensor:
            return b"".join(lines[: i + 1])
    raise SystemExit("bench_engine: no sensor block followed by another line in the dialog log")


def simulated_dialog() -> tuple[str, bytes]:
    """One connection dialog of unit_1033 at its real fix, from the simulator's writer."""
    try:
        from engine.gsim.dialog_writer import DialogState, Fix, SensorReading, connect_text, log_file_name
    except ImportError as exc:
        raise SystemExit(f"bench_engine: {REAL_LOG} is absent and the simulator's dialog writer is not "
                         f"available ({exc}); set GENIOS_SHARED_DATA to the shared data folder") from None
    t = 1737876121.0  # 2025-01-26T07:22:01Z, the real log's Curr Time
    fix = Fix(61 + 27.509 / 60, 2 + 28.117 / 60, t - 40.0)
    sensors = (
        SensorReading("m_water_vx", "m/s", -0.00987, 44.7),
        SensorReading("m_water_vy", "m/s", -0.09325, 44.7),
        SensorReading("c_wpt_lat", "lat", 6115.0, 53353.4),
        SensorReading("c_wpt_lon", "lon", 245.0, 53353.4),
        SensorReading("m_battery", "volts", 15.06, 59.8),
    )
    state = DialogState(
        vehicle=GLIDER, t_s=t, mission_time_s=263958, mission_name="ew33.mi",
        mission_num="unit_1033-2025-022-0-33", because="pitch not commanded", gps=fix, dr=fix,
        gps_invalid=None, sensors=sensors, waypoint=(61.25, 2.75), waypoint_range_m=None,
        waypoint_bearing_deg=None, waypoint_age_s=None, time_until_dive_s=None,
    )
    return log_file_name(GLIDER, t - 60.0), connect_text(state)


def dialog_source() -> tuple[str, bytes, str]:
    """(log file name, bytes of the first dialog, where they came from), its clock moved to now.

    Relived (tests/relive.py): the same bytes with the clock moved to now, since the engine
    never plans from a fix hours old. The real log and the simulated dialog are both of
    January 2025, so one shift serves both; callers must not shift again.
    """
    from tests.relive import relive_bytes, relive_name, shift_to_now

    shift = shift_to_now()
    if REAL_LOG.is_file():
        name, data, source = REAL_LOG.name, REAL_LOG.read_bytes(), str(REAL_LOG)
    else:
        (name, data), source = simulated_dialog(), "engine.gsim.dialog_writer (shared data absent)"
    return relive_name(name, shift), first_dialog(relive_bytes(data, shift)), source


# --- a dockserver tree and its config -------------------------------------------------------

FOLDERS = ("logs", "to-glider", "from-glider", "archive")


def make_site(root: Path, dockserver: dict | None = None, poll_interval_s: float = 1, gliders=(GLIDER,),
              folders=FOLDERS) -> Path:
    """unit_1033's virtual mooring in the Norwegian trench, its dockserver tree at `<root>/ds`.

    `dockserver` is the glider's dockserver section (the local tree when None); every glider in
    `gliders` gets the same mission and rules. Returns the config file's path.
    """
    ds = root / "ds"
    entries = []
    for name in gliders:
        for sub in folders:
            (ds / name / sub).mkdir(parents=True, exist_ok=True)
        entries.append({
            "name": name,
            "dockserver": dockserver if dockserver is not None else {"path": str(ds)},
            "mission": {"type": "virtual_mooring", "target": [61.25, 2.75], "radius_m": 500},
            "flow": {"type": "uniform", "u_mps": 0.0, "v_mps": 0.0},
            "mode": "autonomous",
            "safety": {"max_first_waypoint_km": 30, "max_leg_km": 30, "operating_area": NORTH_SEA},
        })
    config = root / "genios.yaml"
    config.write_text(yaml.safe_dump(
        {"state_dir": str(root / "state"), "poll_interval_s": poll_interval_s, "horizon_h": 24,
         "gliders": entries}, sort_keys=False))
    return config


def logs_dir(root: Path) -> Path:
    return root / "ds" / GLIDER / "logs"


def verified_plans(root: Path) -> int:
    journal = Journal(root / "state" / "journal.sqlite", readonly=True)
    try:
        return len(journal.plans(GLIDER, ("verified",)))
    finally:
        journal.close()


# --- 1. log byte to verified upload ------------------------------------------------------
# The three trials every dockserver benchmark times (bench_sftp, bench_sfmc): `config` names
# the tree at `<root>/ds` through whichever backend; `who` starts each failure's line.

def warm_trial(config: Path, root: Path, name: str, chunk: bytes, who: str = "bench_engine",
               profile: cProfile.Profile | None = None) -> tuple[float, int]:
    """Seconds from the append to the cycle that verified the upload, and the cycles it took.

    The engine is warm: opened, and one idle cycle done on the empty log.
    """
    engine = Engine(load_config(config)).open()
    try:
        log = logs_dir(root) / name
        log.touch()
        [idle] = engine.run_once()
        if idle.error or idle.new_surfacings:
            raise SystemExit(f"{who}: the idle cycle failed: {idle.error or idle}")
        if profile:
            profile.enable()
        t0 = time.perf_counter()
        with open(log, "ab") as f:
            f.write(chunk)
        for cycles in range(1, 4):
            [report] = engine.run_once()
            if report.uploads:
                break
        elapsed = time.perf_counter() - t0
        if profile:
            profile.disable()
    finally:
        engine.close()
    if not report.uploads or report.uploads[0].state != "verified":
        raise SystemExit(f"{who}: no verified upload after {cycles} cycles: {report.error or report}")
    return elapsed, cycles


def running_trial(config: Path, root: Path, name: str, chunk: bytes, poll_s: float, who: str) -> float:
    """The running engine (`Engine.run`, polling every `poll_s`): the byte appended at a random
    moment between polls; seconds until its "plan verified" event (events are tailed from the
    journal every 0.25 s, so an upper bound)."""
    engine = Engine(load_config(config)).open()
    verified_at: list[float] = []
    done = threading.Event()

    def sink(event):
        if event.what == "plan verified" and not verified_at:
            verified_at.append(time.perf_counter())
            done.set()

    engine.add_sink(sink)
    log = logs_dir(root) / name
    log.touch()
    stop = threading.Event()
    runner = threading.Thread(target=engine.run, args=(stop,), daemon=True)
    runner.start()
    try:
        time.sleep(poll_s + random.uniform(0.0, poll_s))
        t0 = time.perf_counter()
        with open(log, "ab") as f:
            f.write(chunk)
        if not done.wait(poll_s + 30):
            raise SystemExit(f"{who}: the running engine did not verify an upload")
    finally:
        stop.set()
        runner.join(30)
        engine.close()
    return verified_at[0] - t0


def genios_command() -> list[str]:
    script = Path(sys.executable).with_name("genios")
    return [str(script)] if script.is_file() else [sys.executable, "-m", "engine.cli"]


def cold_trial(config: Path, root: Path, name: str, chunk: bytes, who: str = "bench_engine") -> float:
    """Seconds for a fresh `genios engine run --once` process to upload and verify: the baseline,
    what a cron-style handler would pay (interpreter, imports, config, journal, whole log, plan)."""
    (logs_dir(root) / name).write_bytes(chunk)
    t0 = time.perf_counter()
    done = subprocess.run([*genios_command(), "engine", "run", "--once", "--config", str(config)],
                          capture_output=True, text=True, cwd=REPO, timeout=120)
    elapsed = time.perf_counter() - t0
    if done.returncode != 0 or verified_plans(root) != 1:
        raise SystemExit(f"{who}: the cold `genios engine run --once` did not verify an upload "
                         f"(exit {done.returncode}): {done.stderr.strip()[-400:]}")
    return elapsed


def local_warm_trial(root: Path, name: str, chunk: bytes, profile: cProfile.Profile | None = None) -> tuple[float, int]:
    """A warm trial on the local backend, checked in the journal and in to-glider afterwards."""
    result = warm_trial(make_site(root), root, name, chunk, profile=profile)
    if verified_plans(root) != 1 or not (root / "ds" / GLIDER / "to-glider" / "goto_l10.ma").is_file():
        raise SystemExit("bench_engine: the journal does not hold exactly one verified plan")
    return result


def measure_upload(profile: bool) -> tuple[dict, str, str]:
    name, chunk, source = dialog_source()
    with tempfile.TemporaryDirectory(prefix="bench_engine_") as tmp:
        tmp = Path(tmp)
        local_warm_trial(tmp / "first", name, chunk)   # imports and first-call costs, not timed
        warm, cycles = [], []
        for i in range(WARM_TRIALS):
            elapsed, n = local_warm_trial(tmp / f"warm{i}", name, chunk)
            warm.append(elapsed)
            cycles.append(n)
            shutil.rmtree(tmp / f"warm{i}")
        cold = [cold_trial(make_site(tmp / f"cold{i}"), tmp / f"cold{i}", name, chunk) for i in range(COLD_TRIALS)]
        profile_text = ""
        if profile:
            prof = cProfile.Profile()
            for i in range(5):
                local_warm_trial(tmp / f"prof{i}", name, chunk, prof)
            out = io.StringIO()
            pstats.Stats(prof, stream=out).sort_stats("cumulative").print_stats(30)
            profile_text = out.getvalue()
    value, base = statistics.median(warm), statistics.median(cold)
    result = figure("log byte to verified upload (local dockserver, warm engine, first dialog of "
                    + ("the real unit_1033 log)" if source == str(REAL_LOG) else "a simulated unit_1033 log)"),
                    value, "s", "cold start: a fresh `genios engine run --once` process on the same tree", base,
                    f"< {TARGET_S} s")
    summary = (f"log byte -> verified upload: median {value * 1000:.1f} ms over {WARM_TRIALS} fresh trees "
               f"(min {min(warm) * 1000:.1f}, max {max(warm) * 1000:.1f} ms; cycles needed: "
               f"{sorted(set(cycles))}) from {source}\n"
               f"  baseline cold `genios engine run --once`: median {base * 1000:.0f} ms over {COLD_TRIALS} "
               f"-> ratio {base / value:.1f}; target < {TARGET_S} s: {'met' if value < TARGET_S else 'NOT met'}")
    return result, summary, profile_text


# --- 2. waypoint generation ---------------------------------------------------------------

def grays_reef_case(fix=GRAYS_REEF_FIX):
    """(glider config, fix time, glider current) for the shipped Gray's Reef mooring."""
    with tempfile.TemporaryDirectory(prefix="bench_engine_cfg_") as state:
        config = load_config(GRAYS_REEF, state_dir=state)
    g = config.glider("usf-sam")
    # the shelf's true ocean as an analytic field (its demo ADCIRC file replaced by the flow it was
    # written from): the perfect forecast these figures have always been measured on
    truth = analytic_twin(config.simulation.glider("usf-sam").flow_spec)
    g = dataclasses.replace(g, flow=flow_from_spec(truth))
    t = config.simulation.start_time_s if config.simulation is not None else 1678406400.0
    here = g.flow.velocity(*fix, t)   # the glider's own estimate: the flow where it is
    return g, float(t), (float(here.u), float(here.v)), config.horizon_h * 3600.0


def time_plan(runs: int, integrator: str, fix=GRAYS_REEF_FIX) -> tuple[float, object]:
    from bench_waypoints import median_time_s   # the waypoint benchmark's own timer, shared
    from engine.gplan.tracking import plan_genios

    g, t, current, horizon_s = grays_reef_case(fix)

    def plan():
        return plan_genios(fix, t, g.mission, 0, g.glider, g.flow, horizon_s=horizon_s,
                           glider_current=current, rules=g.safety, integrator=integrator)

    return median_time_s(plan, runs), plan()


def measure_waypoints(fix=GRAYS_REEF_FIX, what: str = "in transit") -> tuple[dict, str]:
    time_plan(1, "sweeps", fix)   # warm
    value, plan = time_plan(PLAN_RUNS, "sweeps", fix)
    base, base_plan = time_plan(STEPWISE_RUNS, "stepwise", fix)
    end, base_end = plan.predicted_surfacing, base_plan.predicted_surfacing
    if len(plan.waypoints) != len(base_plan.waypoints) or max(
            abs(a - b) for w, v in zip(plan.waypoints, base_plan.waypoints) for a, b in zip(w, v)) > 1e-6:
        raise SystemExit("bench_engine: the stepwise baseline planned different waypoints: not a fair baseline")
    result = figure(f"waypoint generation {what}: plan_genios, 24 h horizon, 4 h surfacings, Gray's Reef tide + "
                    "residual, its safety rules", value, "s",
                    "same plan, path integrated one scalar RK4 step at a time (integrator=stepwise)", base,
                    f"< {TARGET_S} s")
    summary = (f"waypoint generation {what}: median {value * 1000:.1f} ms over {PLAN_RUNS} runs, "
               f"{len(plan.waypoints)} waypoints, next surfacing {end[0]:.4f} {end[1]:.4f}\n"
               f"  baseline stepwise RK4: median {base * 1000:.0f} ms over {STEPWISE_RUNS} runs "
               f"(same surfacing {base_end[0]:.4f} {base_end[1]:.4f}) -> ratio {base / value:.1f}; "
               f"target < {TARGET_S} s: {'met' if value < TARGET_S else 'NOT met'}")
    return result, summary


def main() -> int:
    p = arguments(__doc__)
    p.add_argument("--profile", action="store_true", help="also print a cProfile of 5 warm log-to-upload runs")
    args = p.parse_args()

    upload, upload_text, profile_text = measure_upload(args.profile)
    plan, plan_text = measure_waypoints()
    # On station the next dive's aim point is chosen among 33 predicted candidates: the costly case.
    station, station_text = measure_waypoints(STATION_FIX, "on station (33 aim points predicted)")
    if profile_text:   # never mixed into the one JSON object on stdout
        print(profile_text, file=sys.stderr if args.json else sys.stdout)
    show([upload, plan, station], args.json, text="\n".join((upload_text, plan_text, station_text)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
