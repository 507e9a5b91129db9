"""The error every recording problem is reported as: the file and the reason."""


class RecordingError(Exception):
    """A recording that cannot be written or read; the message names the file and the reason."""

    def __init__(self, path: str, reason: str) -> None:
        super().__init__(f"{path}: {reason}")
        self.path = path
        self.reason = reason

    def __reduce__(self) -> tuple[type, tuple[str, str]]:
        # by its arguments, so that it comes back whole from a worker process (a campaign's)
        return type(self), (self.path, self.reason)
