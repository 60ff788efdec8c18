"""`genios alerts list` (what called a pilot, and did it arrive) and `genios alerts test` (does each channel work)."""
from __future__ import annotations

import json
import socket
from datetime import datetime, timezone

from engine.commands.common import add_config_args, load, number
from engine.errors import UsageError


def register(sub) -> None:
    p = sub.add_parser("alerts", help="the alerts that called a pilot, or a test through every channel",
                       description="Alerts: the engine calls a pilot when the glider or the engine needs one "
                                   "(configured in alerts:, see config/README.md).")
    actions = p.add_subparsers(dest="action", metavar="ACTION", required=True)

    ls = actions.add_parser("list", help="every alert sent, and its delivery through each channel",
                            description="The alerts in the journal, oldest first, each with its deliveries.")
    add_config_args(ls)
    ls.add_argument("--open", action="store_true", help="only troubles not yet cleared")
    ls.add_argument("--limit", type=number(1, 10 ** 9, integer=True), metavar="N", help="only the newest N")
    ls.add_argument("--json", action="store_true", help="one JSON object")
    ls.set_defaults(func=list_alerts)

    test = actions.add_parser("test", help="send a test alert through every channel and say what each did",
                              description="Sends one test alert through every configured channel (each tried "
                                          "once, all at once) and reports each result; exit 1 if any failed.")
    add_config_args(test, glider=False)
    test.add_argument("--channel", action="append", metavar="NAME", help="only this channel (repeatable)")
    test.add_argument("--json", action="store_true", help="one JSON object")
    test.set_defaults(func=test_channels)


def list_alerts(args) -> int:
    from engine.journal.store import Journal

    config = load(args)
    glider = config.glider(args.glider).name if args.glider or len(config.gliders) == 1 else None
    journal = Journal(config.journal_path, create=False, readonly=True)
    try:
        rows = journal.alerts(glider, limit=args.limit)
        if args.open:
            still = {a["id"] for a in journal.open_alerts(glider)}
            rows = [r for r in rows if r["id"] in still]
    finally:
        journal.close()
    if args.json:
        print(json.dumps({"alerts": [_json(r) for r in rows]}, indent=2))
        return 0
    if not rows:
        print("no alerts" + (" open" if args.open else " yet"))
        return 0
    for r in rows:
        print(f"#{r['id']} {r['time']} {r['glider']} {r['kind']} {r['state']}: {r['text']}")
        for d in r["deliveries"]:
            print(f"    {d['channel']}: {_delivery(d)}")
        if not r["deliveries"] and r["kind"] != "test":
            print("    (no channel takes this kind: journaled and logged only)")
    return 0


def _delivery(d: dict) -> str:
    n = d["attempts"]
    tries = f"{n} attempt{'s' if n != 1 else ''}"
    if d["state"] == "delivered":
        return f"delivered ({tries}, {d['updated_at']})"
    if d["state"] == "failed":
        return f"FAILED after {tries}: {d['last_error']}"
    if n == 0:
        return "pending"
    return f"pending, retrying ({tries} so far): {d['last_error']}"


def _json(r: dict) -> dict:
    return {"id": r["id"], "kind": r["kind"], "glider": r["glider"], "time": r["time"], "state": r["state"],
            "text": r["text"], "key": r["key"],
            "deliveries": [{"channel": d["channel"], "state": d["state"], "attempts": d["attempts"],
                            "last_error": d["last_error"], "updated_at": d["updated_at"]} for d in r["deliveries"]]}


def test_channels(args) -> int:
    from engine.alerts.alert import Alert, RAISED, TEST
    from engine.alerts.delivery import deliver_now
    from engine.journal.store import Journal, JournalError

    config = load(args)
    channels = list(config.alerts.channels)
    if not channels:
        raise UsageError(f"{config.path}: no alert channels configured (alerts.channels; see config/README.md)")
    if args.channel:
        unknown = [n for n in args.channel if n not in {c.name for c in channels}]
        if unknown:
            raise UsageError(f"{config.path}: no alert channel named {unknown[0]!r} (configured: "
                             f"{', '.join(c.name for c in channels)})")
        channels = [c for c in channels if c.name in args.channel]
    now = datetime.now(timezone.utc)
    gliders = ", ".join(g.name for g in config.gliders)
    text = (f"GENIoS test alert from {socket.gethostname()} ({config.path}, gliders {gliders}): if you read this, "
            "this channel reaches you")
    journal = None
    try:
        journal = Journal(config.journal_path, create=False)
    except JournalError:
        pass    # no engine has run here yet: the test still goes out, just not journaled
    try:
        alert_id = journal.record_alert(gliders, TEST, TEST, now.isoformat(), RAISED, text, now, {"by": "alerts test"},
                                        []) if journal is not None else None
        alert = Alert(alert_id, TEST, gliders, now, RAISED, text)
        results = deliver_now(alert, channels, journal=journal, clock=lambda: datetime.now(timezone.utc))
    finally:
        if journal is not None:
            journal.close()
    by_name = {c.name: c for c in channels}
    if args.json:
        print(json.dumps({"alert": alert.to_json(), "channels": [
            {"name": r.channel, "type": by_name[r.channel].type, "what": by_name[r.channel].describe(),
             "delivered": r.ok, "result": r.said} for r in results]}, indent=2))
    else:
        for r in results:
            print(f"{r.channel} ({by_name[r.channel].describe()}): "
                  f"{'delivered: ' if r.ok else 'FAILED: '}{r.said}")
    return 0 if all(r.ok for r in results) else 1
