"""What the engine remembers and tells: the journal (SQLite), the events read from it, outages, the heartbeat file."""
