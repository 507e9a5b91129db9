"""The error a replay stops on once started (exit 1): nobody subscribed, no emulator answered."""


class ReplayError(Exception):
    """The replay could not go on; the message says why."""
