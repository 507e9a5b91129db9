"""The per-user directory of the bench's Unix sockets (Zenoh endpoints, local CAN channels).

Only the user may enter it (mode 0700), so nobody else can listen in a member's place or read
its frames.
"""

import os
from pathlib import Path


class RuntimeDirError(ValueError):
    """A socket directory the bench refuses to use; the message names it and why."""


def private_dir(path: Path) -> Path:
    """Create ``path`` (and missing parents) with mode 0700 and check it is ours.

    :raises RuntimeDirError: owned by another user, or a symlink (someone else could then
        listen in our place).
    """
    path.mkdir(mode=0o700, parents=True, exist_ok=True)
    info = path.lstat()
    if info.st_uid != os.getuid() or path.is_symlink():
        raise RuntimeDirError(
            f"socket directory {path}: owned by uid {info.st_uid} or a symlink, refusing to use it"
        )
    if info.st_mode & 0o077:
        path.chmod(0o700)
    return path


def socket_dir() -> Path:
    """The directory for the bench's Unix sockets, created with mode 0700.

    ``$XDG_RUNTIME_DIR/rcm-hil`` when that is set, else ``/tmp/rcm-hil-<uid>``.

    :raises RuntimeDirError: see :func:`private_dir`.
    """
    runtime = os.environ.get("XDG_RUNTIME_DIR")
    return private_dir(
        Path(runtime) / "rcm-hil" if runtime else Path(f"/tmp/rcm-hil-{os.getuid()}")
    )
