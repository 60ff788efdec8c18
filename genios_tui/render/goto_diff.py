"""The proposed goto file beside the one last uploaded: what the pilot approves is what changes."""
from __future__ import annotations

import difflib


def goto_diff(previous: str | None, proposed: str, *, previous_name: str = "last uploaded",
              proposed_name: str = "proposed") -> list[str]:
    """Unified diff lines (no trailing newlines); a first upload says so instead."""
    if previous is None:
        return ["(nothing uploaded before: the whole file is new)"]
    lines = list(difflib.unified_diff(previous.splitlines(), proposed.splitlines(), previous_name, proposed_name,
                                      lineterm="", n=1))
    return lines or ["(the same as the last uploaded file)"]
