"""Who is on the other end of the control socket: what the kernel says, not what the client says.

A client's own words (`args.by`, its hello's name) are whatever it chose to send; the
journal records who changed a mode or approved a plan. The socket's peer credentials
(SO_PEERCRED: the uid of the process that connected) cannot be made up, so they are
the record; a name the client gives is kept only as a note beside them.
"""
from __future__ import annotations

import pwd
import socket
import struct

_CREDENTIALS = struct.Struct("3i")     # struct ucred: pid, uid, gid


def peer_of(sock: socket.socket) -> str:
    """'uid 1000 (alice)' for the process at the other end of a Unix socket."""
    try:
        _, uid, _ = _CREDENTIALS.unpack(sock.getsockopt(socket.SOL_SOCKET, socket.SO_PEERCRED,
                                                        _CREDENTIALS.size))
    except (AttributeError, OSError, struct.error):   # not Linux, or the peer already gone
        return "an unknown peer"
    try:
        return f"uid {uid} ({pwd.getpwuid(uid).pw_name})"
    except KeyError:
        return f"uid {uid}"


def who_did_it(peer: str, claimed) -> str:
    """The journal's `by`: the peer, and what the client calls its user (if anything) as a note."""
    if not isinstance(claimed, str) or not claimed.strip():
        return peer
    claimed = " ".join(claimed.split())[:80]
    return f"{peer} (client says {claimed!r})"
