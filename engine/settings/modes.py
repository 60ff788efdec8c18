"""The engine's modes, in the pilot's words: manual (a pilot approves each plan), autonomous (the engine
uploads what passes the checks), dry_run (it records what it would upload and sends nothing)."""

MODES = ("manual", "autonomous", "dry_run")
