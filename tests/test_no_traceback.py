"""No traceback in front of a pilot, whatever the input: every command over a table of bad ones.

Each row runs the real `genios` command line through `engine.cli.main` in this process (what it
prints to stdout and stderr captured, a command that would block for ever stopped by an alarm) and
asserts: exit status 2 (or 1 where the command ran and found a problem), one line on stderr naming
what is wrong, no `Traceback` anywhere. One row per command also runs in a process of its own, so
what only a real process shows (the interpreter's last words, a full disk on stdout) is seen too.
"""
from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest
import yaml

from tests.in_process import genios, genios_process

ROOT = Path(__file__).resolve().parent.parent
MOORING = ROOT / "config" / "sim-grays-reef-mooring.yaml"


@pytest.fixture(scope="module")
def bad(tmp_path_factory) -> dict[str, Path]:
    """A folder of bad inputs: pipes, folders, garbage, a config whose state folder is a file..."""
    d = tmp_path_factory.mktemp("bad")
    paths = {"dir": d / "folder", "fifo": d / "pipe", "garbage": d / "garbage.bin", "latin1": d / "latin1.yaml",
             "state_file": d / "state-is-a-file", "missing": d / "nowhere" / "x.yaml"}
    paths["dir"].mkdir()
    os.mkfifo(paths["fifo"])
    paths["garbage"].write_bytes(bytes(range(256)) * 4)
    paths["latin1"].write_bytes("gliders:\n  - name: caf\xe9\n".encode("latin-1"))
    paths["state_file"].write_text("not a folder\n")
    glider = {"name": "usf-sam", "dockserver": {"path": str(d / "ds")},
              "mission": {"type": "virtual_mooring", "target": [31.3, -80.1333]}}
    paths["config"] = d / "genios.yaml"
    paths["config"].write_text(yaml.safe_dump({"state_dir": str(d / "state"), "gliders": [glider]}))
    paths["config_state_file"] = d / "state-file.yaml"
    paths["config_state_file"].write_text(yaml.safe_dump({"state_dir": str(paths["state_file"]),
                                                          "gliders": [glider]}))
    return paths




CASES = [
    # (command line with {placeholders}, expected exit status, words on stderr)
    ("log parse {fifo}", 2, "is a named pipe, not a regular file"),
    ("log parse {dir}", 2, "is a folder"),
    ("log parse {missing}", 2, "No such file"),
    ("goto read {fifo}", 2, "is a named pipe"),
    ("goto read {garbage}", 2, "is not text"),
    ("goto write --waypoint 95,2", 2, "latitude 95"),
    ("goto write --waypoint 1,2 -o {fifo}", 2, "is a named pipe, not a regular file: refusing to replace it"),
    ("goto write --waypoint 1,2 -o {dir}", 2, "is a folder"),
    ("goto write --waypoint 1,2 --legs 0", 2, "num_legs_to_run 0"),
    ("engine status --config {fifo}", 2, "is a named pipe"),
    ("engine status --config {dir}", 2, "is a folder"),
    ("engine status --config {latin1}", 2, "not UTF-8"),
    ("engine status --config {missing}", 2, "No such file"),
    ("engine status --config {garbage}", 2, "not UTF-8"),
    ("engine run --once --config {config_state_file}", 2, "state-is-a-file"),
    ("engine status --config {config_state_file}", 0, "usf-sam"),
    ("engine run --once --config {config} --state-dir {state_file}", 2, "state-is-a-file"),
    ("plan approve --config {config} --plan 999", 2, "no journal"),
    ("plan approve --config {config} --plan 99999999999999999999999", 2, "must be at most"),
    ("plan approve --config {config} --plan -1", 2, "must be at least 1"),
    ("plan approve --config {config} --plan abc", 2, "is not a whole number"),
    ("plan show --config {config} 0", 2, "must be at least 1"),
    ("plan list --config {config} --glider nobody", 2, "no glider named 'nobody'"),
    ("mode set yolo --config {config}", 2, "invalid choice"),
    ("sim run --config {config} --hours 1 --dockserver {dir}", 2, "the file has no simulation section"),
    ("sim run --config " + str(MOORING) + " --hours 1e9 --dockserver {dir}", 2, "must be at most"),
    ("sim run --config " + str(MOORING) + " --hours 1 --speedup inf --dockserver {dir}", 2, "not a finite"),
    ("simulate --config " + str(MOORING) + " --hours nan", 2, "not a finite"),
    ("simulate --config " + str(MOORING) + " --hours inf", 2, "not a finite"),
    ("simulate --config {config} --hours 1", 2, "simulation"),
    ("config check --config {latin1}", 2, "not UTF-8"),
    ("route --config {config}", 2, "no fix in the journal and no simulation start"),
    ("route --config {config} --planner dijkstra", 2, "invalid choice"),
    ("route --config {config} --objective money", 2, "invalid choice"),
    ("route --config {config} --speeds 0,0.3", 2, "must be at least 0.1"),
    ("route --config {config} --speeds 1e-9", 2, "must be at least 0.1"),
    ("route --config {config} --speeds 0.2,fast", 2, "is not a number"),
    ("route --config {config} --speeds 0.1,0.2,0.3,0.4,0.5,0.6,0.7", 2, "give 1 to 6 speeds"),
    ("route --config {config} --speeds nan", 2, "is not a finite number"),
    ("route --config {garbage}", 2, "not UTF-8"),
    ("route --config " + str(MOORING) + " --glider nobody", 2, "no glider named 'nobody'"),
    ("flow compare --config {dir}", 2, "is a folder"),
    ("flow compare --config {garbage}", 2, "not UTF-8"),
    ("flow compare --config {config}", 2, "no journal"),
    ("flow compare --config {config} --state-dir {state_file}", 2, "state-is-a-file"),
    ("flow compare --config {config} --state-dir {dir}", 2, "no journal"),
    ("flow compare --config {config} --glider nobody", 2, "no glider named 'nobody'"),
    ("flow compare --config {config} --json --csv", 2, "not allowed with"),
    ("frobnicate", 2, "invalid choice"),
]


@pytest.mark.slow
@pytest.mark.parametrize("command, status, words", CASES, ids=[c[0] for c in CASES])
def test_every_command_refuses_bad_input_in_one_line(bad, command, status, words):
    args = [a.format(**{k: str(v) for k, v in bad.items()}) for a in command.split()]
    done = genios(*args)
    assert "Traceback" not in done.stderr + done.stdout, done.stderr
    assert done.returncode == status, (done.returncode, done.stderr)
    assert words in done.stderr + done.stdout, done.stderr
    if status == 2:
        assert len(done.stderr.strip().splitlines()) == 1, done.stderr


def test_output_to_a_full_disk_is_one_line(bad):
    with open("/dev/full", "w") as full:
        done = genios_process("goto", "write", "--waypoint", "1,2", stdout=full, cwd=ROOT)
    assert done.returncode == 2
    assert done.stderr.strip() == "genios goto: cannot write the output: No space left on device"


# ---------------------------------------------------------------------------- configurations no glider could fly

MISSION = """\
state_dir: ./state
gliders:
  - name: usf-sam
    dockserver: {path: ./ds}
    mission: {type: virtual_mooring, target: [31.3, -80.1333]}
    mode: autonomous
    glider: {speed_mps: 0.28}
    flow: {type: uniform, u_mps: 0.05, v_mps: 0.1}
    safety: {operating_area: [[30.8, -81.2], [31.8, -81.2], [31.8, -79.6], [30.8, -79.6]]}
simulation:
  start_time: 2023-03-10T00:00:00Z
  gliders:
    - name: usf-sam
      start: [31.4, -80.87]
      surfacing: {every_min: 240}
      goto: {waypoints: [[31.3, -80.1333]]}
      flow: {type: uniform, u_mps: 0.05, v_mps: 0.1}
"""
BOMB = """\
a: &a ["x","x","x","x","x","x","x","x","x"]
b: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a]
c: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b]
d: &d [*c,*c,*c,*c,*c,*c,*c,*c,*c]
e: &e [*d,*d,*d,*d,*d,*d,*d,*d,*d]
f: &f [*e,*e,*e,*e,*e,*e,*e,*e,*e]
g: &g [*f,*f,*f,*f,*f,*f,*f,*f,*f]
"""
UNFLYABLE = {
    # name: (the file, the line the problem is on, what `genios config check` says after the file's name and line)
    "bow-tie area": (MISSION.replace("[31.8, -79.6], [30.8, -79.6]", "[30.8, -79.6], [31.8, -79.6]"), 9,
                     "gliders[0].safety.operating_area: its edges [1]-[2] and [3]-[0] cross or touch: list the "
                     "vertices in order around the area, each once (a bow-tie or a figure eight is two areas, "
                     "not one)"),
    "target on the edge": (MISSION.replace("target: [31.3, -80.1333]", "target: [31.8, -80.1333]"), 5,
                           "gliders[0].mission.target: [31.8, -80.1333] is 0 m from the edge of "
                           "safety.operating_area: the planner keeps its waypoints 300 m clear of the edge, so it "
                           "could never steer the glider there"),
    "speed 1e-9 m/s": (MISSION.replace("speed_mps: 0.28", "speed_mps: 1.0e-9"), 7,
                       "gliders[0].glider.speed_mps: must be >= 0.1, got 1e-09"),
    "tide period 1e-300 s": (MISSION.replace("flow: {type: uniform, u_mps: 0.05, v_mps: 0.1}\n    safety",
                                             "flow: {type: tide, major_mps: 0.2, period_s: 1.0e-300}\n    safety"),
                             8, "gliders[0].flow.period_s: must be >= 3600, got 1e-300"),
    "u_mps 1e308": (MISSION.replace("u_mps: 0.05, v_mps: 0.1}\n    safety", "u_mps: 1.0e+308, v_mps: 0.1}\n    safety"),
                    8, "gliders[0].flow.u_mps: must be <= 3, got 1e+308"),
    "a merge key supplying mode": (MISSION.replace("    mode: autonomous\n", "    <<: {mode: autonomous}\n"), 6,
                                   "'<<' (a YAML merge key) is refused: it hides which line sets a setting; write the "
                                   "settings out (an anchor and alias may share a whole section)"),
    "a seven-line alias bomb": (BOMB, 5, "the alias *d repeats 7381 values, taking the file past 50000 keys and "
                                         "values (an alias counting all it repeats): a configuration never is this "
                                         "large"),
    "10,000-deep nesting": ("gliders: " + "[" * 10_000 + "]" * 10_000 + "\n", 1,
                            "lists and mappings nested more than 32 deep: a configuration never is (the rest is not "
                            "read)"),
}


@pytest.fixture(scope="module")
def unflyable(tmp_path_factory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("unflyable")
    out = {}
    for n, (name, (text, _, _)) in enumerate(UNFLYABLE.items()):
        out[name] = d / f"unflyable-{n}.yaml"
        out[name].write_text(text)
    (d / "flyable.yaml").write_text(MISSION)
    return out


def test_the_mission_the_unflyable_files_are_made_from_flies(unflyable, tmp_path):
    """Each case below is one change to a file that loads and uploads plans."""
    done = genios("simulate", "--config", str(unflyable["bow-tie area"].parent / "flyable.yaml"), "--hours", "8",
                  "--state-dir", str(tmp_path / "run"))
    assert done.returncode == 0, done.stderr
    assert list((tmp_path / "run" / "dockserver" / "usf-sam" / "archive").glob("*goto_l10.ma"))


@pytest.mark.slow
@pytest.mark.parametrize("name", list(UNFLYABLE))
def test_a_configuration_no_glider_could_fly_is_one_line_naming_its_line_and_nothing_is_flown(
        unflyable, tmp_path, name):
    path, (_, line, message) = unflyable[name], UNFLYABLE[name]
    done = genios("config", "check", "--config", str(path))
    assert (done.returncode, done.stdout, done.stderr) == (2, "", f"genios config: {path}:{line}: {message}\n")
    done = genios("simulate", "--config", str(path), "--hours", "8", "--state-dir", str(tmp_path / "run"))
    assert (done.returncode, done.stderr) == (2, f"genios simulate: {path}:{line}: {message}\n")
    assert not (tmp_path / "run" / "dockserver").exists()    # no glider flown, nothing uploaded


# ---------------------------------------------------------------------------- a journal damaged by hand

DAMAGES = {
    # name: (the SQL that damages a real journal, what the one line says is wrong)
    "bad JSON": ("UPDATE surfacings SET data = '{not json' WHERE id = 2",
                 "surfacings row 2 is damaged (data is not the JSON GENIoS writes: Expecting property name enclosed "
                 "in double quotes: line 1 column 2 (char 1))"),
    "a text fix_time": ("UPDATE surfacings SET fix_time = 'yesterday' WHERE id = 2",
                        "surfacings row 2 is damaged (fix_time 'yesterday' is not a UTC time)"),
    "lat = inf": ("UPDATE surfacings SET lat = 9e999 WHERE id = 2",
                  "surfacings row 2 is damaged (lat inf is not a finite number within ±90)"),
    "a plan's details": ("UPDATE plans SET details = '{\"legs\": [{\"start\": [Infinity, 0]}]}' WHERE id = 3",
                         "plans row 3 is damaged (details is not the JSON GENIoS writes: Infinity is not a number "
                         "GENIoS writes)"),
}


@pytest.fixture(scope="module")
def flown(unflyable, tmp_path_factory) -> Path:
    """Twelve hours of the mission (three surfacings, three plans): the real engine's journal, undamaged."""
    run = tmp_path_factory.mktemp("flown") / "run"
    done = genios("simulate", "--config", str(unflyable["bow-tie area"].parent / "flyable.yaml"), "--hours", "12",
                  "--state-dir", str(run))
    assert done.returncode == 0, done.stderr
    return run / "state"


def damaged(flown: Path, tmp_path: Path, name: str) -> Path:
    import shutil
    import sqlite3

    state = tmp_path / "state"
    shutil.copytree(flown, state)
    db = sqlite3.connect(state / "journal.sqlite")
    with db:
        db.execute(DAMAGES[name][0])
    db.close()
    return state


@pytest.mark.slow
@pytest.mark.parametrize("command", ["report --out {out}", "flow compare", "engine status", "plan show"])
@pytest.mark.parametrize("name", list(DAMAGES))
def test_a_damaged_journal_row_is_one_line_naming_it(unflyable, flown, tmp_path, name, command):
    """Every command that must read the row says which row is damaged and how, in one line (exit status 2)."""
    state = damaged(flown, tmp_path, name)
    config = unflyable["bow-tie area"].parent / "flyable.yaml"
    args = command.format(out=tmp_path / "report").split()
    done = genios(*args, "--config", str(config), "--state-dir", str(state))
    if command.startswith("plan show") and name != "a plan's details":
        assert done.returncode == 0, done.stderr      # the newest plan does not need the damaged surfacing
        return
    journal = state / "journal.sqlite"
    assert (done.returncode, done.stderr) == (2, f"genios {args[0]}: the journal {journal}: {DAMAGES[name][1]}: "
                                                 "restore the journal from a backup\n")


@pytest.mark.slow
def test_plan_list_leaves_a_damaged_plan_out_saying_so(unflyable, flown, tmp_path):
    state = damaged(flown, tmp_path, "a plan's details")
    config = unflyable["bow-tie area"].parent / "flyable.yaml"
    done = genios("plan", "list", "--config", str(config), "--state-dir", str(state))
    what = DAMAGES["a plan's details"][1]
    assert done.returncode == 1
    assert done.stderr == (f"genios plan: the journal {state / 'journal.sqlite'}: {what}: restore the journal from a "
                           "backup (not listed)\n")
    assert [line.split()[0] for line in done.stdout.splitlines()] == ["#1", "#2"]


# ---------------------------------------------------------------------------- a dockserver that lies


@pytest.fixture(scope="module")
def lying(tmp_path_factory) -> dict[str, Path]:
    """Configs whose dockserver holds a named pipe, a link to /dev/zero, a garbage lease, a known_hosts of garbage."""
    d = tmp_path_factory.mktemp("lying")
    paths = {}
    for case in ("fifo", "zero", "lease"):
        glider = {"name": "usf-sam", "dockserver": {"path": str(d / case / "ds")},
                  "mission": {"type": "virtual_mooring", "target": [31.3, -80.1333]}}
        for sub in ("logs", "to-glider", "from-glider", "archive", ".genios-staging"):
            (d / case / "ds" / "usf-sam" / sub).mkdir(parents=True)
        paths[case] = d / case / "genios.yaml"
        paths[case].write_text(yaml.safe_dump({"state_dir": str(d / case / "state"), "gliders": [glider]}))
    goto = d / "{}" / "ds" / "usf-sam" / "to-glider" / "goto_l10.ma"
    os.mkfifo(str(goto).format("fifo"))
    os.symlink("/dev/zero", str(goto).format("zero"))
    (d / "lease" / "ds" / "usf-sam" / ".genios-staging" / "lease.json").write_text('{"heartbeat": "whenever"}')
    subprocess.run(["ssh-keygen", "-q", "-t", "ed25519", "-N", "", "-f", str(d / "key")], check=True)
    (d / "known_hosts").write_bytes(b"127.0.0.1 ssh-ed25519 AAAA\xff\xfe\n")
    ssh = {"host": "127.0.0.1", "port": 1, "user": "pilot", "key_file": str(d / "key"),
           "known_hosts": str(d / "known_hosts")}
    glider = {"name": "usf-sam", "dockserver": {"path": "/srv/ds", "ssh": ssh},
              "mission": {"type": "virtual_mooring", "target": [31.3, -80.1333]}}
    paths["known_hosts"] = d / "ssh.yaml"
    paths["known_hosts"].write_text(yaml.safe_dump({"state_dir": str(d / "ssh-state"), "gliders": [glider]}))
    return paths


LIES = [
    # (command line, expected exit status, words in the output)
    ("engine run --once --config {fifo}", 1, "to-glider/goto_l10.ma: is a named pipe, not a regular file"),
    ("engine run --once --config {zero}", 1, "to-glider/goto_l10.ma: is a link to /dev/zero, outside"),
    ("engine run --once --config {lease}", 0, "lease.json cannot be read (no engine_id field): taking the glider over"),
    ("dockserver check --config {known_hosts}", 1, "known_hosts file"),
    ("engine run --once --config {known_hosts}", 1, "is not UTF-8 text (at byte 26)"),
]


@pytest.mark.parametrize("command, status, words", LIES, ids=[c[0] for c in LIES])
def test_a_dockserver_that_lies_is_one_line_never_a_hang_or_a_traceback(lying, command, status, words):
    args = [a.format(**{k: str(v) for k, v in lying.items()}) for a in command.split()]
    done = genios(*args)
    assert "Traceback" not in done.stderr + done.stdout, done.stderr
    assert "internal error" not in done.stderr + done.stdout, done.stderr
    assert done.returncode == status, (done.returncode, done.stderr)
    assert words in done.stderr + done.stdout, done.stderr


# ---------------------------------------------------------------------------- each command once as a process


def first_row_of_each_command(rows, inputs):
    seen: dict[str, tuple] = {}
    for row in rows:
        seen.setdefault(row[0].split()[0], (*row, inputs))
    return seen


SMOKE = list({**first_row_of_each_command(CASES, "bad"), **first_row_of_each_command(LIES, "lying")}.values())


@pytest.mark.parametrize("command, status, words, inputs", SMOKE, ids=[c[0] for c in SMOKE])
def test_each_command_as_a_process_refuses_bad_input_in_one_line(request, command, status, words, inputs):
    """The rows above once more, one per command, each in a fresh interpreter as a pilot runs it."""
    paths = request.getfixturevalue(inputs)
    args = [a.format(**{k: str(v) for k, v in paths.items()}) for a in command.split()]
    done = genios_process(*args, cwd=ROOT)
    assert "Traceback" not in done.stderr + done.stdout, done.stderr
    assert done.returncode == status, (done.returncode, done.stderr)
    assert words in done.stderr + done.stdout, done.stderr
    if status == 2:
        assert len(done.stderr.strip().splitlines()) == 1, done.stderr


def test_a_damaged_journal_as_a_process_is_one_line(unflyable, flown, tmp_path):
    state = damaged(flown, tmp_path, "bad JSON")
    config = unflyable["bow-tie area"].parent / "flyable.yaml"
    done = genios_process("report", "--out", str(tmp_path / "report"), "--config", str(config), "--state-dir",
                          str(state), cwd=ROOT)
    assert (done.returncode, done.stderr) == (2, f"genios report: the journal {state / 'journal.sqlite'}: "
                                                 f"{DAMAGES['bad JSON'][1]}: restore the journal from a backup\n")
