"""The one error type of bad configuration: where (file, key path) and why."""


class ConfigError(ValueError):
    """Bad configuration. The message names the file, the key path and the reason."""

    def __init__(self, source: str, key_path: str, reason: str) -> None:
        where = f"{source}: {key_path}" if key_path else source
        super().__init__(f"{where}: {reason}")
        self.source = source
        self.key_path = key_path
        self.reason = reason

    def __reduce__(self) -> tuple[type, tuple[str, str, str]]:
        # by its arguments, so that it comes back from a worker process (a campaign's) as the
        # bad input it is; as a ConfigError, whose arguments these are (a subclass's differ)
        return ConfigError, (self.source, self.key_path, self.reason)
