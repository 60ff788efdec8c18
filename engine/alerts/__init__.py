"""Alerts: the engine calls a pilot when the glider or the engine needs one.

    journal + heartbeat files --facts--> conditions (pure) --pager (pure)--> alerts in the journal
                                                                              |
                                            a worker thread per channel (email, webhook, command):
                                            sent, retried with backoff, every attempt journaled

- `alert`: the message itself, one JSON object {"kind", "glider", "time", "state", "text"}.
- `conditions`: what is wrong right now (overdue, abort, health, engine, off_mission), a pure
  function of the facts, the time and the thresholds (table-tested like the gate).
- `pager`: what to send (raised, reminder, cleared), a pure function of the conditions and
  the alerts still open in the journal: one alert per event, a reminder while it lasts,
  a cleared message when it ends.
- `facts`: what the journal and the heartbeat files say, read for the conditions.
- `channels` and `delivery`: how it calls, off the engine's threads, so a dead mail server
  never slows a cycle.
- `watch`: what the engine runs once per loop; `watchdog`: what a systemd timer runs to
  call a pilot when the engine itself is gone.
- `settings`: the `alerts:` configuration section.
"""
