"""A real dockserver folder tree and a real config file for engine tests."""
from __future__ import annotations

import hashlib

from pathlib import Path

import pytest
import yaml

from engine.slocum.dialog import glider_from_name
from tests.relive import relive_bytes, relive_name, shift_to_now

REAL_LOG = "unit_1033_20250126T072155_network_net_0.log"
LATER_LOG = "unit_1033_20250126T115841_network_net_0.log"
# A box around the Norwegian-trench deployment of unit_1033.
NORTH_SEA = [[60.5, 1.0], [62.5, 1.0], [62.5, 4.5], [60.5, 4.5]]


class Site:
    """A dockserver root with one glider's folders, and a config that points at it."""

    def __init__(self, root: Path, glider: str = "unit_1033"):
        self.root = root
        self.glider = glider
        self.ds = root / "ds"
        for sub in ("logs", "to-glider", "from-glider", "archive"):
            (self.ds / glider / sub).mkdir(parents=True, exist_ok=True)
        self.state = root / "state"
        self.config = root / "genios.yaml"
        self.shift = shift_to_now()   # the real logs' clock, moved so their surfacings are recent

    @property
    def logs(self) -> Path:
        return self.ds / self.glider / "logs"

    @property
    def goto(self) -> Path:
        return self.ds / self.glider / "to-glider" / "goto_l10.ma"

    @property
    def goto_sha256(self) -> str | None:
        """The goto file in to-glider as its hash (None while there is none), to compare with an upload's."""
        return hashlib.sha256(self.goto.read_bytes()).hexdigest() if self.goto.exists() else None

    def verified_upload(self, report):
        """A cycle's one upload, checked as a pilot would: verified, and in to-glider alone, byte for byte."""
        assert report.error is None, report.error
        [upload] = report.uploads
        assert upload.state == "verified" and upload.sha256 == self.goto_sha256
        assert self.goto.read_text() == upload.goto_text
        assert [p.name for p in self.goto.parent.iterdir()] == ["goto_l10.ma"]
        return upload

    def write_config(self, mode="autonomous", **glider_overrides) -> Path:
        glider = {
            "name": self.glider,
            "dockserver": {"path": str(self.ds)},
            "mission": {"type": "virtual_mooring", "target": [61.25, 2.75], "radius_m": 500},
            "flow": {"type": "uniform", "u": 0.0, "v": 0.0},
            "mode": mode,
            "safety": {"max_first_waypoint_km": 30, "max_leg_km": 30, "operating_area": NORTH_SEA},
        }
        glider.update(glider_overrides)
        data = {"state_dir": str(self.state), "poll_interval_s": 1, "horizon_h": 24, "gliders": [glider]}
        self.config.write_text(yaml.safe_dump(data, sort_keys=False))
        return self.config

    def drop_log(self, source: Path, name: str | None = None, *, relive: bool = True) -> Path:
        """Put a dialog log into logs/, by default relived: its clock moved to now (tests/relive.py).

        A real log of another vehicle becomes this site's glider's (its name in the dialogs and the
        file name replaced): the engine never takes another vehicle's dialog for its glider's.
        """
        name, data = name or source.name, source.read_bytes()
        vehicle = glider_from_name(source.name)
        if vehicle is not None and vehicle != self.glider:
            name, data = name.replace(vehicle, self.glider, 1), data.replace(vehicle.encode(), self.glider.encode())
        if not relive:
            target = self.logs / name
            target.write_bytes(data)
            return target
        target = self.logs / relive_name(name, self.shift)
        target.write_bytes(relive_bytes(data, self.shift))
        return target


@pytest.fixture
def site(tmp_path) -> Site:
    return Site(tmp_path)


@pytest.fixture
def real_logs(dialog_logs) -> list[Path]:
    """The two real unit_1033 surfacings, earliest first."""
    return [dialog_logs / REAL_LOG, dialog_logs / LATER_LOG]
