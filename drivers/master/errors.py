"""The master's failures, each naming the node and the object it concerns."""


def object_name(index: int, subindex: int) -> str:
    """An object dictionary address as the bench prints it: 0xIIII:SS."""
    return f"0x{index:04X}:{subindex:02X}"


class SdoError(Exception):
    """An SDO transfer that failed: aborted by either side, timed out, or answered wrongly.

    `abort_code` is the CiA 301 abort code when there was one (server's or client's), else None.
    """

    def __init__(
        self, node: int, index: int, subindex: int, reason: str, abort_code: int | None = None
    ) -> None:
        super().__init__(f"node {node}: SDO {object_name(index, subindex)}: {reason}")
        self.node = node
        self.index = index
        self.subindex = subindex
        self.reason = reason
        self.abort_code = abort_code


class BootError(Exception):
    """Booting a drive failed; `obj` is the object concerned (0xIIII:SS) or None (e.g. no
    boot-up message, no statusword confirmation)."""

    def __init__(self, node: int, reason: str, obj: str | None = None) -> None:
        where = f" at {obj}" if obj else ""
        super().__init__(f"boot of node {node} failed{where}: {reason}")
        self.node = node
        self.obj = obj
        self.reason = reason
