"""SFMC's archive names: a file sent to a glider is kept as `archive/YYYYMMDDTHHMMSS_<name>`.

The one definition of that name. It lives with the Slocum formats (which import nothing
above them) because the dialog log prints it too (`archiving >.../to-glider/goto_l20.ma<
as >.../archive/20220101T145129_goto_l20.ma< Successful`); `engine.dockserver.base`
re-exports it for the archive folder's listing.
"""
from __future__ import annotations

import re
from datetime import datetime, timezone

_ARCHIVE_NAME = re.compile(r"^(\d{8}T\d{6})_(.+)$")


def parse_archive_name(name: str) -> tuple[datetime, str] | None:
    """`20250126T072301_goto_l10.ma` -> (2025-01-26 07:23:01 UTC, "goto_l10.ma"); None if not that form."""
    m = _ARCHIVE_NAME.match(name)
    if m is None:
        return None
    try:
        stamp = datetime.strptime(m.group(1), "%Y%m%dT%H%M%S").replace(tzinfo=timezone.utc)
    except ValueError:
        return None
    return stamp, m.group(2)
