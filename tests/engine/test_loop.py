"""The running engine: a thread per glider, a command queue answered at once, events from the journal."""
from __future__ import annotations

import queue
import threading

import pytest
import yaml

from engine.config import load_config
from engine.dockserver.local import LocalDockserver
from engine.run.loop import Engine

WAIT_S = 30.0   # an upper bound for things that happen within a poll or two; never a speed assertion


class HungDockserver(LocalDockserver):
    """A dockserver that stops answering (a black-holed link) until released."""

    release = threading.Event()
    entered = threading.Event()

    def list_logs(self):
        HungDockserver.entered.set()
        HungDockserver.release.wait()
        return super().list_logs()


def _backend(g):
    cls = HungDockserver if g.name == "ghost" else LocalDockserver
    return cls(g.dockserver.path, g.name)


@pytest.fixture
def running(site):
    """Start an engine (in a thread) for the site's config; yields (engine, events queue)."""
    started = []

    def start(**engine_kwargs):
        engine = Engine(load_config(site.config), **engine_kwargs).open()
        events: queue.Queue = queue.Queue()
        engine.add_sink(events.put)
        stop = threading.Event()
        thread = threading.Thread(target=engine.run, args=(stop,), daemon=True)
        thread.start()
        started.append((engine, stop, thread))
        return engine, events

    yield start
    HungDockserver.release.set()
    for engine, stop, thread in started:
        stop.set()
        thread.join(timeout=WAIT_S)
        engine.close()


def next_event(events: queue.Queue, what: str):
    while True:
        event = events.get(timeout=WAIT_S)
        if event.what == what:
            return event


def test_a_hung_dockserver_holds_up_only_its_own_glider(site, real_logs, running, tmp_path):
    HungDockserver.release.clear()
    HungDockserver.entered.clear()
    site.write_config(mode="autonomous")
    data = yaml.safe_load(site.config.read_text())
    data["gliders"].append(dict(data["gliders"][0], name="ghost"))
    (site.ds / "ghost" / "logs").mkdir(parents=True)
    for sub in ("to-glider", "from-glider", "archive"):
        (site.ds / "ghost" / sub).mkdir()
    site.config.write_text(yaml.safe_dump(data, sort_keys=False))
    site.drop_log(real_logs[0])

    engine, events = running(dockserver_for=_backend)
    assert HungDockserver.entered.wait(WAIT_S)          # ghost's first poll is stuck...
    upload = next_event(events, "plan verified")         # ...and unit_1033 is flown all the same
    assert upload.glider == "unit_1033" and site.goto.exists()
    assert not HungDockserver.release.is_set()
    HungDockserver.release.set()


def test_commands_are_answered_and_their_effects_come_back_as_events(site, real_logs, running):
    site.write_config(mode="manual")
    site.drop_log(real_logs[0])
    engine, events = running()
    proposed = next_event(events, "plan proposed")
    next_event(events, "plan held")
    assert not site.goto.exists()

    answer = engine.submit("approve", "unit_1033", by="pilot test").result(timeout=WAIT_S)
    assert answer.ok and f"plan #{proposed.plan_id} approved" in answer.text
    upload = next_event(events, "plan verified")        # the worker was woken: no waiting for the next poll
    assert upload.plan_id == proposed.plan_id and upload.kind == "upload"
    assert site.goto.exists()

    answer = engine.submit("mode", "unit_1033", mode="autonomous", by="pilot test").result(timeout=WAIT_S)
    assert answer.ok and answer.text == "unit_1033: mode manual -> autonomous"
    mode = next_event(events, "mode")
    assert mode.kind == "mode" and mode.details["to"] == "autonomous"


@pytest.mark.parametrize("name, glider, args, words", [
    ("approve", "unit_1033", {}, "no plan to approve"),
    ("approve", "unit_1033", {"plan_id": 99}, "there is no plan #99"),
    ("mode", "unit_1033", {"mode": "yolo"}, "unknown mode 'yolo'"),
    ("mode", "nobody", {"mode": "manual"}, "this engine does not fly nobody"),
    ("dance", None, {}, "unknown command 'dance'"),
])
def test_a_refused_command_says_why(site, running, name, glider, args, words):
    site.write_config(mode="manual")
    engine, _ = running()
    answer = engine.submit(name, glider, **args).result(timeout=WAIT_S)
    assert not answer.ok and words in answer.text
