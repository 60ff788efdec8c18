"""Errors a pilot can act on: each carries one sentence naming the file, line or setting."""


class UsageError(Exception):
    """Bad command-line input: printed as one line by the CLI, exit status 2."""


class ConfigError(ValueError):
    """A configuration file that must not be used: names the file and the setting."""


class StartupError(Exception):
    """The engine cannot start here (state folder, journal, lock): one line, exit status 2."""
