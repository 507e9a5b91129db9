"""Checking an output file before anything is started for it."""

from pathlib import Path

from rcm_hil.config.errors import ConfigError


def check_output(path: Path, option: str) -> None:
    """Make sure the file ``path`` (and the logs beside it) can be written; ``option`` names
    where it came from, for the message.

    :raises ConfigError: a directory, or a place this user cannot write.
    """
    if path.is_dir():
        raise ConfigError(option, "", f"{path} is a directory, not a file")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        existed = path.exists()
        with open(path, "ab"):  # the only sure test: permissions, read-only mounts, /proc …
            pass
        if not existed:
            path.unlink()
    except OSError as exc:
        raise ConfigError(option, "", f"{path}: cannot write there: {exc.strerror}") from None
