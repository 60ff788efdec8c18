"""The engine's control socket: how clients (the TUI, `genios mode set`, `genios plan approve`,
`genios engine stop`) watch and steer a running engine.

    protocol.py   the wire format: versioned newline-delimited JSON, one message a line
    snapshot.py   what a client needs to draw its panes, built from the journal (read-only)
    server.py     the socket in the state folder (owner-only), a bounded number of clients, one thread
    peer.py       who is asking: the socket's peer credentials, recorded as who did it
    client.py     the blocking client the CLI and the TUI's reader thread use

No Textual here: the engine runs headless.
"""
