"""The TUI's one line to the engine: a reader thread that connects, reads, and comes back.

It reads the engine's control socket and only posts messages to the app (snapshots,
events, answers, connected, disconnected); the app never blocks on the socket except
to send a command line. When the engine goes away the link says so once and tries
again every RETRY_S, asking on its return for the events after the last one it saw.
"""
from __future__ import annotations

import threading
from pathlib import Path
from typing import Callable

from engine.control.client import ConnectionLost, ControlClient, EngineNotRunning
from genios_tui import messages as m

RETRY_S = 1.0


class EngineLink:
    def __init__(self, state_dir: Path | str, post: Callable):
        self.state_dir = Path(state_dir)
        self._post = post
        self._closed = threading.Event()
        self._client: ControlClient | None = None
        self.last_event_id: int | None = None
        self.connected = False

    def run(self) -> None:
        """The reader thread's body, until `close()`."""
        said_down = None
        while not self._closed.is_set():
            try:
                client = ControlClient.connect(self.state_dir, client="genios tui", after=self.last_event_id)
            except EngineNotRunning as exc:
                if said_down != str(exc):
                    said_down = str(exc)
                    self._post(m.EngineDisconnected(str(exc)))
                self._closed.wait(RETRY_S)
                continue
            self._client, self.connected, said_down = client, True, None
            self._post(m.EngineConnected(client.hello))
            try:
                for message in client.messages():
                    self._dispatch(message)
            except ConnectionLost as exc:
                reason = str(exc)
            finally:
                self._client, self.connected = None, False
                client.close()
            if self._closed.is_set():
                return
            said_down = reason
            self._post(m.EngineDisconnected(reason))
            self._closed.wait(RETRY_S)

    def _dispatch(self, message: dict) -> None:
        kind = message["type"]
        if kind == "snapshot":
            snapshot = message.get("snapshot") or {}
            if self.last_event_id is None:
                self.last_event_id = snapshot.get("last_event_id")
            self._post(m.SnapshotArrived(snapshot))
        elif kind == "event":
            event = message.get("event") or {}
            if isinstance(event.get("id"), int):
                self.last_event_id = max(self.last_event_id or 0, event["id"])
            self._post(m.EventArrived(event))
        elif kind in ("ack", "reject"):
            text = message.get("text") if kind == "ack" else message.get("reason")
            details = message.get("details") if isinstance(message.get("details"), dict) else {}
            self._post(m.CommandAnswered(message.get("id"), kind == "ack", str(text or ""), details))

    def send(self, name: str, glider: str | None = None, **args) -> str | None:
        """Send a command; its id, or None when there is no engine to send it to."""
        client = self._client
        if client is None:
            return None
        try:
            return client.send_command(name, glider, **args)
        except ConnectionLost:
            return None

    def close(self) -> None:
        self._closed.set()
        client = self._client
        if client is not None:
            client.close()
