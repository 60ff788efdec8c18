"""What the engine link tells the app (posted from its reader thread)."""
from __future__ import annotations

from textual.message import Message


class EngineConnected(Message):
    def __init__(self, hello: dict):
        super().__init__()
        self.hello = hello


class EngineDisconnected(Message):
    def __init__(self, reason: str):
        super().__init__()
        self.reason = reason


class SnapshotArrived(Message):
    def __init__(self, snapshot: dict):
        super().__init__()
        self.snapshot = snapshot


class EventArrived(Message):
    def __init__(self, event: dict):
        super().__init__()
        self.event = event


class CommandAnswered(Message):
    def __init__(self, message_id: str | None, ok: bool, text: str, details: dict):
        super().__init__()
        self.message_id, self.ok, self.text, self.details = message_id, ok, text, details
