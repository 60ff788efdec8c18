"""Shared test fixtures.

`shared_data` is the folder of real files no one here wrote (../shared/data beside
the checkout). On a user's fresh clone it may be absent and those tests skip with
a reason; in CI (CI=true) its absence is a failure, never a skip.
"""
from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import settings

# Shared machines are noisy: no per-example deadline anywhere. CI replays the same
# examples every run, so a red CI is reproducible, never a lucky draw.
settings.register_profile("genios", deadline=None)
settings.register_profile("genios-ci", deadline=None, derandomize=True, print_blob=True)
settings.load_profile("genios-ci" if os.environ.get("CI") == "true" else "genios")

REPO_ROOT = Path(__file__).resolve().parent.parent

# ---------------------------------------------------------------------------- the suite on every core
#
# `make test` runs pytest-xdist with `--dist loadgroup`: tests go one by one to whichever worker is free,
# except those that share something expensive built once (a mission flown, a module's engine), which go
# together to one worker so it is built once per session, not once per worker. The group is the folder
# of the shared fixture's conftest.py for session-wide ones (a mission several files read), the module
# for module-wide ones; a test that asks for a fixture by name at run time says its group itself.
CHEAP_SESSION_FIXTURES = {"shared_data", "dialog_logs", "goto_files", "sshd_installed", "tmp_path_factory",
                          "worker_id", "testrun_uid"}


def shared_group(item) -> str | None:
    info = getattr(item, "_fixtureinfo", None)
    if info is None:
        return None
    session, module = [], False
    for name in info.names_closure:
        defs = info.name2fixturedefs.get(name)
        if not defs:
            continue
        scope, where = defs[-1].scope, defs[-1].baseid
        if not where:       # a plugin's (pytest-asyncio's event loop policy): shared by all, built in no time
            continue
        if scope == "session" and name not in CHEAP_SESSION_FIXTURES:
            session.append(where)      # the folder whose conftest.py flies it
        elif scope in ("package", "module", "class"):
            module = True
    if session:
        return sorted(session)[0]
    if module:
        return item.nodeid.split("::")[0]
    return None


@pytest.hookimpl(optionalhook=True)   # known only where pytest-xdist is loaded (not with -p no:xdist)
def pytest_xdist_auto_num_workers(config):
    """`-n auto`: two workers a core. Much of the suite waits, not computes (on sshd and a relayed link's
    deadlines, on engine and report subprocesses, on a terminal's screen, on fsyncs): a second worker per
    core computes meanwhile."""
    return 2 * len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else 2 * (os.cpu_count() or 1)


def pytest_sessionstart(session):
    """xdist's controller, before it starts the workers (its own hook runs last): the bytecode each worker
    would otherwise write for itself, written once on every core (tests/bytecode_warmup.py)."""
    config = session.config
    if hasattr(config, "workerinput") or not getattr(config.option, "numprocesses", None):
        return
    from tests.bytecode_warmup import modules_to_warm, warm

    warm(config, modules_to_warm(config.args or [REPO_ROOT / "tests"]),
         (REPO_ROOT / "engine", REPO_ROOT / "genios_tui"))


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.get_closest_marker("xdist_group") is None:
            group = shared_group(item)
            if group is not None:
                item.add_marker(pytest.mark.xdist_group(group))


@pytest.fixture(autouse=True)
def _genios_logger_as_it_was():
    """`genios` commands run in-process take over the "genios" logger (setup_logging); give it back, so
    a later test's caplog sees the engine's lines whatever ran before it on the same worker."""
    from tests.in_process import genios_logger_kept

    with genios_logger_kept():
        yield
SHARED_DATA = Path(os.environ.get("GENIOS_SHARED_DATA", REPO_ROOT.parent / "shared" / "data"))


@pytest.fixture(scope="session")
def shared_data() -> Path:
    if not (SHARED_DATA / "README.md").is_file():
        message = f"real test data folder {SHARED_DATA} is absent"
        if os.environ.get("CI") == "true":
            pytest.fail(message + " (CI must have it)")
        pytest.skip(message + "; set GENIOS_SHARED_DATA to run these tests")
    return SHARED_DATA


@pytest.fixture(scope="session")
def dialog_logs(shared_data: Path) -> Path:
    return shared_data / "slocum" / "dialog_logs"


@pytest.fixture(scope="session")
def goto_files(shared_data: Path) -> Path:
    return shared_data / "slocum" / "goto"


# ---------------------------------------------------------------------------- wall-clock figures, never asserted


@pytest.fixture
def timings(request):
    """`timings(name, seconds, baseline_name, baseline_s, target_s)`: a wall-clock figure of this test.

    Tests assert what happens, never how fast (a shared machine is noisy); how long it took is a figure
    that tests/benchmarks/bench_deadlines.py collects by running the test with $GENIOS_TIMINGS set to a
    file, one JSON line per figure. Without it nothing is written.
    """
    import json

    path = os.environ.get("GENIOS_TIMINGS")

    def record(name: str, seconds: float, baseline_name: str, baseline_s: float, target_s: float) -> None:
        if path:
            with open(path, "a") as f:
                f.write(json.dumps({"test": request.node.nodeid, "name": name, "value": seconds,
                                    "baseline": {"name": baseline_name, "value": baseline_s},
                                    "target": target_s}) + "\n")

    return record


# ---------------------------------------------------------------------------- a real OpenSSH server


@pytest.fixture(scope="session")
def sshd_installed() -> None:
    """Skip (with the reason) where OpenSSH's server is not installed; in CI that is a failure."""
    from tests.sshd import missing_reason

    reason = missing_reason()
    if reason is not None:
        if os.environ.get("CI") == "true":
            pytest.fail(reason + " (CI must have it: .ci/run installs openssh-server)")
        pytest.skip(reason + "; the SSH/SFTP tests need a real sshd")


@pytest.fixture
def make_sshd(tmp_path_factory, sshd_installed):
    """`make_sshd()` starts a fresh sshd on 127.0.0.1 (throwaway keys); all are stopped after the test."""
    from engine.dockserver import ssh
    from tests.sshd import Sshd

    started = []

    def make():
        server = Sshd(tmp_path_factory.mktemp("sshd")).start()
        started.append(server)
        return server

    ssh._BACKOFFS.clear()       # a failure of an earlier test must not delay this one's first connect
    yield make
    for server in started:
        server.stop()


@pytest.fixture
def make_relay():
    """`make_relay(port)`: a TCP relay to 127.0.0.1:port for link faults (tests/tcp_relay.py)."""
    from tests.tcp_relay import Relay

    relays = []

    def make(port: int) -> Relay:
        relays.append(Relay(port))
        return relays[-1]

    yield make
    for relay in relays:
        relay.stop()


# ---------------------------------------------------------------------------- a stand-in SFMC web API


@pytest.fixture
def make_sfmc(monkeypatch):
    """`make_sfmc(root)` starts the stand-in SFMC API (tests/sfmc_server.py) serving `<root>/<glider>/...`
    in a process of its own on 127.0.0.1, with its credentials in SFMC_CLIENT_ID / SFMC_SECRET."""
    from engine.dockserver import sfmc, sfmc_api
    from tests.sfmc_server import StandIn

    started = []

    def make(root):
        server = StandIn(root)
        started.append(server)
        monkeypatch.setenv("SFMC_CLIENT_ID", server.client_id)
        monkeypatch.setenv("SFMC_SECRET", server.secret)
        return server

    # an earlier test's rate limit, token, backoff or unanswered upload must not reach this one
    sfmc._BACKOFFS.clear()
    sfmc._UNKNOWN.clear()
    sfmc._FOLDERS.clear()
    sfmc_api.RATE_LIMITS._until.clear()
    sfmc_api.TOKENS._tokens.clear()
    yield make
    for server in started:
        server.stop()
