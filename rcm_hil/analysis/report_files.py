"""Writing a report's page and figures into its directory (``--report DIR``)."""

from collections.abc import Mapping
from pathlib import Path

from rcm_hil.config.errors import ConfigError


def check_report_dir(directory: Path, option: str = "--report") -> None:
    """Refuse, before any work, a report directory that is a file.

    :raises ConfigError: ``directory`` exists and is not a directory.
    """
    if directory.exists() and not directory.is_dir():
        raise ConfigError(option, "", f"{directory} is not a directory")


def write_report(
    directory: Path,
    page_name: str,
    page: str,
    figures: Mapping[str, bytes],
    option: str = "--report",
) -> Path:
    """Write ``page`` (HTML) as ``directory/page_name`` and each figure as its own PNG beside
    it (the page embeds them too); creates ``directory``. Returns the page's path.

    :raises ConfigError: the directory cannot be created or written.
    """
    try:
        directory.mkdir(parents=True, exist_ok=True)
        for name, data in figures.items():
            (directory / name).write_bytes(data)
        path = directory / page_name
        path.write_text(page, encoding="utf-8")
    except OSError as exc:
        raise ConfigError(
            option, "", f"{directory}: cannot write there: {exc.strerror or exc}"
        ) from None
    return path
