"""What produced a recording: the host it ran on and the versions of the software it ran.

The supervisor's ``/run/metadata`` and the recorder's start record both carry it, from here.
"""

import importlib.metadata
import platform
import socket

#: The distributions whose versions a recording names (beside the interpreter's).
DISTRIBUTIONS = ("rcm-hil", "python-can", "eclipse-zenoh", "mcap", "numpy", "canopen", "pyyaml")


def provenance() -> dict[str, object]:
    """``host``: this machine's host name; ``versions``: the Python version and each of
    :data:`DISTRIBUTIONS`' installed version ("not installed" where it is missing)."""
    versions = {"python": platform.python_version()}
    for name in DISTRIBUTIONS:
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return {"host": socket.gethostname(), "versions": versions}
