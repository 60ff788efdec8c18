"""The dockserver: one interface (`Dockserver`), a local-folder backend, and the log watcher."""
