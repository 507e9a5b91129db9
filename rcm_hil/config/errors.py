"""The one error type of bad configuration: where (file, key path) and why."""


class ConfigError(ValueError):
    """Bad configuration. The message names the file, the key path and the reason."""

    def __init__(self, source: str, key_path: str, reason: str) -> None:
        where = f"{source}: {key_path}" if key_path else source
        super().__init__(f"{where}: {reason}")
        self.source = source
        self.key_path = key_path
        self.reason = reason
