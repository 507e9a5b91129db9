"""NMT master: module-control commands to the drives (CiA 301 §7.2.8.3.1)."""

from drivers.codec.nmt import NmtCommand, encode_nmt
from drivers.transport.can_port import CanPort


class NmtMaster:
    """Sends NMT commands on a port, always addressed to one node (never the broadcast 0), so
    that a bench sharing its bus with other devices only commands its own drives."""

    def __init__(self, port: CanPort) -> None:
        self.port = port

    def command(self, command: NmtCommand, node: int) -> None:
        """Send `command` to `node` (1..127)."""
        if not 1 <= node <= 127:
            raise ValueError(f"NMT node id {node} outside 1..127")
        self.port.send(encode_nmt(command, node))

    def reset_communication(self, node: int) -> None:
        self.command(NmtCommand.RESET_COMMUNICATION, node)

    def start(self, node: int) -> None:
        self.command(NmtCommand.START, node)

    def stop(self, node: int) -> None:
        self.command(NmtCommand.STOP, node)
