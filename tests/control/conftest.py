"""A real engine (threads, journal, dockserver folder) serving its real control socket."""
from __future__ import annotations

import json
import socket
import threading
import time

import pytest

from engine.config import load_config
from tests.engine.conftest import REAL_LOG, LATER_LOG, Site
from engine.control import protocol as p
from engine.control.server import ControlServer
from engine.run.loop import Engine

WAIT_S = 30.0   # an upper bound for what happens within a poll or two; never a speed assertion


class Served:
    def __init__(self, config_path, **engine_kwargs):
        self.engine = Engine(load_config(config_path), **engine_kwargs).open()
        self.server = ControlServer(self.engine).start()
        self.engine.add_sink(self.server.on_event)
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self.engine.run, args=(self.stop,), daemon=True)
        self.thread.start()
        self.state_dir = self.engine.config.state_dir

    def shut(self) -> None:
        if self.engine.journal is None:
            return      # shut already
        self.stop.set()
        self.thread.join(timeout=WAIT_S)
        self.server.close()
        self.engine.close()


@pytest.fixture
def site(tmp_path) -> Site:
    return Site(tmp_path)


@pytest.fixture
def real_logs(dialog_logs):
    return [dialog_logs / REAL_LOG, dialog_logs / LATER_LOG]


@pytest.fixture
def served(site):
    """`served()` starts an engine with its socket for the site's config; all are stopped afterwards."""
    started: list[Served] = []

    def start(**engine_kwargs) -> Served:
        s = Served(site.config, **engine_kwargs)
        started.append(s)
        return s

    yield start
    for s in started:
        s.shut()


# ---------------------------------------------------------------------------- a client as raw as a hostile one


def connect_raw(state_dir, *, hello: bool = True):
    """A client socket, as raw as a hostile one: connected, the engine's first line read, hello said."""
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.settimeout(WAIT_S)
    deadline = time.monotonic() + WAIT_S
    while True:
        try:
            s.connect(str(p.socket_path(state_dir)))
            break
        except BlockingIOError:             # the backlog is full for a moment: the engine drains it
            assert time.monotonic() < deadline, "the engine never took the connection"
            time.sleep(0.01)
    f = s.makefile("rwb")
    first = json.loads(f.readline())
    if hello and first["type"] == "hello":
        say(f, {"v": 1, "type": "hello", "client": "abuse"})
    return s, f, first


def say(f, obj) -> None:
    f.write((obj if isinstance(obj, bytes) else json.dumps(obj).encode()) + b"\n")
    f.flush()


def next_of(f, kind, message_id=None):
    while True:
        line = f.readline()
        assert line, f"the server hung up while we waited for a {kind}"
        message = json.loads(line)
        if message["type"] == kind and (message_id is None or message.get("id") == message_id):
            return message


def no_tracebacks(caplog) -> None:
    bad = [r for r in caplog.records if r.exc_info or r.levelname in ("ERROR", "CRITICAL")]
    assert not bad, [r.getMessage() for r in bad[:3]]
