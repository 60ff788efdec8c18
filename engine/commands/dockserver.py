"""`genios dockserver check --config F`: can the engine reach and use each glider's dockserver?

What a pilot runs before trusting a deployment. For each configured glider (or the
one named) it opens the backend exactly as the engine does (`engine.run.loop.dockserver_for`:
over SSH that means the pinned host key, the one key file, every timeout), then:
the glider's folders are there, its newest logs, a file can be written, read back and
removed in `.genios-staging`, and a staged file can be renamed into to-glider (into a
probe folder inside it, so nothing the dockserver could send is ever there). Nothing
of the engine's (its claim, a queued goto file) is touched.

Exit status 0 when every check passed, 1 when any failed, 2 for a bad configuration.
"""
from __future__ import annotations

import secrets
import time
from datetime import datetime, timezone

from engine.commands.common import add_config_args, load

NAME = "dockserver"
NEWEST_SHOWN = 3


def register(sub) -> None:
    p = sub.add_parser(NAME, help="check that each glider's dockserver can be reached and written",
                       description="Check the dockserver of each configured glider as the engine would use it.")
    actions = p.add_subparsers(dest="dockserver_action", metavar="ACTION", required=True)
    check = actions.add_parser(
        "check", help="connect, verify the host key, list the folders and newest logs, test writing",
        description="Connect to each glider's dockserver as the engine does (over SSH: the pinned host key, the "
        "key file, the timeouts), list its folders and newest logs, and check that .genios-staging and "
        "to-glider are writable (to-glider through a probe folder: no file the dockserver could send is ever "
        "put there). Prints a report; exit status 0 when all is well, 1 otherwise.")
    add_config_args(check)
    check.set_defaults(func=run_check)


def run_check(args) -> int:
    config = load(args)
    gliders = [config.glider(args.glider)] if args.glider else list(config.gliders)
    failed = [g.name for g in gliders if not _check_glider(g)]
    count = len(gliders)
    if failed:
        print(f"problems with {len(failed)} of {count} glider{'s' if count != 1 else ''}: {', '.join(failed)}")
        return 1
    print(f"all well: {count} glider{'s' if count != 1 else ''} checked")
    return 0


def _say(status: str, text: str) -> None:
    print(f"  {status:<7} {text}")


def _check_glider(g) -> bool:
    from engine.dockserver.base import GLIDER_FOLDERS, STAGING, DockserverError
    from engine.dockserver.listing import log_order
    from engine.run.loop import dockserver_for

    ssh = g.dockserver.ssh
    where = f"{ssh.where}:{g.dockserver.path}/{g.name}" if ssh is not None else f"{g.dockserver.path}/{g.name}"
    print(f"{g.name}: {where}" + ("" if ssh is not None else " (a folder on this machine)"))
    started = time.monotonic()
    try:
        ds = dockserver_for(g)
    except DockserverError as exc:
        _say("FAILED", str(exc))
        return False
    ok = True
    try:
        if ssh is not None:
            _say("ok", f"connected in {time.monotonic() - started:.2f} s; host key {ds.host_key} is the one "
                       f"pinned in {ssh.known_hosts}")
        _say("ok", f"folders {', '.join(GLIDER_FOLDERS)} are there")
        try:
            logs = sorted(ds.list_logs(), key=lambda f: log_order(f.name))
            if not logs:
                _say("ok", "logs: none yet")
            else:
                newest = list(reversed(logs[-NEWEST_SHOWN:]))
                _say("ok", f"logs: {len(logs)} file{'s' if len(logs) != 1 else ''}, newest {_describe(newest[0])}")
                for f in newest[1:]:
                    _say("", _describe(f))
        except DockserverError as exc:
            ok = False
            _say("FAILED", f"cannot list the logs: {exc}")
        probe = f"check-{secrets.token_hex(4)}.probe"
        try:
            ds.write_staging(probe, b"GENIoS write check\n")
            back = ds.read_staging(probe)
            ds.remove_staging(probe)
            if back != b"GENIoS write check\n":
                raise DockserverError(f"{STAGING}/{probe} read back differs from what was written")
            _say("ok", f"{STAGING}: a file written, read back and removed")
        except DockserverError as exc:
            ok = False
            _say("FAILED", f"{STAGING} is not writable: {exc}")
        try:
            ds.probe_to_glider()
            _say("ok", "to-glider: a staged file can be renamed into it (tried in a probe folder, removed again)")
        except DockserverError as exc:
            ok = False
            _say("FAILED", f"to-glider is not writable: {exc}")
    finally:
        ds.close()
    return ok


def _describe(f) -> str:
    when = datetime.fromtimestamp(f.mtime, timezone.utc).strftime("%Y-%m-%d %H:%M:%SZ")
    return f"{f.name} ({f.size / 1000:.1f} kB, written {when})"
