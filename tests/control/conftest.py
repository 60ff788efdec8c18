"""A real engine (threads, journal, dockserver folder) serving its real control socket."""
from __future__ import annotations

import threading

import pytest

from engine.config import load_config
from tests.engine.conftest import REAL_LOG, LATER_LOG, Site
from engine.control.server import ControlServer
from engine.loop import Engine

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
