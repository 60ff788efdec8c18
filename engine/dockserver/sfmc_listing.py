"""SFMC's folder listings as GENIoS reads them: pages, times, and the cutoff for the next one.

`GET .../glider-folder-file-listing/{glider}/{folder}?page=N&lastModifiedAfter=yyyyMMddHHmm`
answers `{"limit": 20, "results": [{"fileName", "dateTimeModified": "YYYY-MM-DD HH:MM:SS",
"fileSize"}]}`, one page at a time from 0 until a short one. `lastModifiedAfter` has a
minute's resolution and includes that minute.

A listing is text from the network, so it is doubted like any input: a page that is
not that shape, a time that is not a time, a size that is not a whole number of bytes,
is a `ListingError` (one line), never a guess. The cutoff for the next listing comes
from the listing's own times, never from this machine's clock: the newest time listed,
but no later than the server's own clock when it answered (its `Date` header), since
some files carry the glider's clock and one stamped ahead of the server would hide
every change made before that time.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from datetime import datetime, timezone
from email.utils import parsedate_to_datetime

from engine.dockserver.base import RemoteFile

IDENTITY = "sfmc"          # the API shows no inode: a file is its name, size and time
_TIME = re.compile(r"(\d{4})-(\d{2})-(\d{2})[ T](\d{2}):(\d{2}):(\d{2})(?:\.\d+)?Z?")
MAX_NAME = 255


class ListingError(ValueError):
    """A listing page that is not what the API describes (str: one line)."""


@dataclass(frozen=True)
class Entry:
    name: str
    modified: datetime      # UTC (SFMC writes its server's time; the glider's, for some files)
    size: int

    def remote_file(self) -> RemoteFile:
        return RemoteFile(self.name, self.size, self.modified.timestamp(), IDENTITY)


def parse_time(text) -> datetime:
    """`YYYY-MM-DD HH:MM:SS` (as the API writes it) as a UTC datetime; ListingError otherwise."""
    m = _TIME.fullmatch(text.strip()) if isinstance(text, str) else None
    if m is None:
        raise ListingError(f"dateTimeModified {str(text)[:40]!r} is not YYYY-MM-DD HH:MM:SS")
    try:
        return datetime(*(int(g) for g in m.groups()), tzinfo=timezone.utc)
    except ValueError as exc:
        raise ListingError(f"dateTimeModified {text!r} is not a time: {exc}") from None


def format_time(t: datetime) -> str:
    return t.astimezone(timezone.utc).strftime("%Y-%m-%d %H:%M:%S")


def cutoff_text(t: datetime) -> str:
    """`lastModifiedAfter`: the minute of `t` (included by the server, so nothing in it is missed)."""
    return t.astimezone(timezone.utc).strftime("%Y%m%d%H%M")


def parse_cutoff(text: str) -> datetime:
    return datetime.strptime(text, "%Y%m%d%H%M").replace(tzinfo=timezone.utc)


def parse_page(body) -> tuple[int, list[Entry]]:
    """(the page size the server says, its entries) from a decoded JSON answer."""
    if not isinstance(body, dict) or not isinstance(body.get("results"), list):
        raise ListingError("a listing page must be an object with a results list")
    limit = body.get("limit", 20)
    if isinstance(limit, bool) or not isinstance(limit, int) or not 1 <= limit <= 10_000:
        raise ListingError(f"a listing page's limit {str(limit)[:20]!r} is not a page size")
    entries = []
    for i, item in enumerate(body["results"]):
        if not isinstance(item, dict):
            raise ListingError(f"listing entry {i} is not an object")
        name, size = item.get("fileName"), item.get("fileSize")
        # a control character (a newline, a NUL) names no dockserver file, and would break the one-line error
        if not isinstance(name, str) or not name or len(name) > MAX_NAME or "/" in name or "\\" in name \
                or any(ord(c) < 32 or ord(c) == 127 for c in name) or name in (".", ".."):
            raise ListingError(f"listing entry {i}: fileName {str(name)[:40]!r} is not a plain file name")
        if isinstance(size, bool) or not isinstance(size, int) or size < 0:
            raise ListingError(f"listing entry {i} ({name!r}): fileSize {str(size)[:20]!r} is not a size in bytes")
        entries.append(Entry(name, parse_time(item.get("dateTimeModified")), size))
    if len(entries) > limit:
        raise ListingError(f"a listing page holds {len(entries)} entries, more than its limit {limit}")
    return limit, entries


def server_time(date_header: str | None) -> datetime | None:
    """The server's clock from an HTTP Date header, or None when there is none worth reading."""
    if not date_header:
        return None
    try:
        t = parsedate_to_datetime(date_header)
    except (TypeError, ValueError, IndexError):
        return None
    return t.astimezone(timezone.utc) if t.tzinfo is not None else None


def next_cutoff(previous: datetime | None, entries: list[Entry], server_now: datetime | None) -> datetime | None:
    """The time the next listing asks from: the newest listed, never past the server's clock, never back."""
    times = [e.modified for e in entries if server_now is None or e.modified <= server_now]
    newest = max(times, default=None)
    if newest is None:
        return previous
    return newest if previous is None else max(previous, newest)
