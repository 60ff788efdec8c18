"""The README shows the three figures: each image it names is in the repository and is a figure of the
size `genios report` draws (so the README never points at a missing or stale-sized picture)."""
from __future__ import annotations

import re

from PIL import Image

from engine.report.canvas import FLOW_PX, OFFSETS_PX, TRACK_PX
from tests_paths import REPO_ROOT


def test_the_readme_shows_the_track_flow_and_offset_figures():
    readme = (REPO_ROOT / "README.md").read_text(encoding="utf-8")
    images = dict((name, path) for path, name in re.findall(r"!\[[^\]]*\]\(((?:[^)]*/)?(\w+)\.png)\)", readme))
    assert set(images) >= {"track", "flow", "offsets"}
    for name, size in (("track", TRACK_PX), ("flow", FLOW_PX), ("offsets", OFFSETS_PX)):
        path = REPO_ROOT / images[name]
        assert path.is_file(), path
        with Image.open(path) as image:
            image.load()
            assert image.size == size, path
        assert path.stat().st_size < 200_000, f"{path}: keep the repository's pictures small"
