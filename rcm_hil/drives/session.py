"""A maintenance session on one CAN bus: SDO transfers one at a time (the bench's own SDO client),
NMT commands, and what the drives send meanwhile (heartbeats, boot-ups, EMCYs) kept for the
report. It is no master: it sends no SYNC, no PDO and no heartbeat of its own.
"""

import time
from typing import Self

from drivers.codec.emcy import EMCY_BASE, Emcy, decode_emcy
from drivers.codec.frame import FUNCTION_CODE_MASK, Frame, FrameError
from drivers.codec.nmt import HEARTBEAT_BASE, NmtState, decode_heartbeat
from drivers.master.nmt_master import NmtMaster
from drivers.master.sdo_client import SdoClient
from drivers.transport.can_port import BusError, CanPort, CycleMarker, open_port


class DriveBus:
    """The bus of a maintenance command, open until `close` (or the end of a `with`)."""

    def __init__(
        self, interface: str, channel: str, *, sdo_timeout: float = 0.5, **kwargs: object
    ) -> None:
        self.port: CanPort = open_port(interface, channel, **kwargs)
        self.nmt = NmtMaster(self.port)
        self.sdo_timeout = sdo_timeout
        self.states: dict[int, NmtState] = {}  # node → the NMT state its last heartbeat gave
        self.boot_ups: dict[int, float] = {}  # node → monotonic s of its last boot-up
        self.emcys: list[tuple[int, Emcy]] = []

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def sdo(self, node: int) -> SdoClient:
        """An SDO client of `node` whose by-catch goes to this session. What is queued goes
        first: another client's answers (a second tool on the bus) must not pass for ours."""
        self.drain()
        return SdoClient(self.port, node, self.dispatch, self.sdo_timeout)

    def drain(self) -> None:
        """Take in what has arrived already."""
        while (item := self.port.recv(0.0)) is not None:
            self.dispatch(item)

    def send(self, frame: Frame) -> None:
        self.port.send(frame)

    def dispatch(self, item: Frame | BusError | CycleMarker) -> None:
        """Keep what a drive sent: heartbeat and boot-up, EMCY (the rest is not ours)."""
        if not isinstance(item, Frame):
            return
        kind = item.can_id & FUNCTION_CODE_MASK
        try:
            if kind == HEARTBEAT_BASE and item.can_id != HEARTBEAT_BASE:
                node, state = decode_heartbeat(item)
                if state is NmtState.BOOTUP:
                    self.boot_ups[node] = time.monotonic()
                    state = NmtState.PRE_OPERATIONAL  # where a boot-up leaves a node
                self.states[node] = state
            elif kind == EMCY_BASE and item.can_id != EMCY_BASE:
                self.emcys.append(decode_emcy(item))
        except (FrameError, ValueError):
            pass  # not what its COB-ID says: a maintenance tool has no use for it

    def receive(self, timeout: float) -> Frame | None:
        """The next frame within `timeout` s (dispatched too), None when none came."""
        item = self.port.recv(timeout)
        if item is None:
            return None
        self.dispatch(item)
        return item if isinstance(item, Frame) else None

    def listen(self, seconds: float) -> None:
        """Take in what the drives send for `seconds` s."""
        deadline = time.monotonic() + seconds
        while (remaining := deadline - time.monotonic()) > 0:
            self.receive(remaining)

    def await_boot_up(self, node: int, since: float, timeout: float) -> bool:
        """Whether `node` sent a boot-up after monotonic `since` within `timeout` s."""
        deadline = time.monotonic() + timeout
        while self.boot_ups.get(node, -1.0) < since:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return False
            self.receive(remaining)
        return True

    def close(self) -> None:
        self.port.close()
