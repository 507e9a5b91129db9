"""The NMT slave of one node: its NMT state, boot-up and heartbeat producer (CiA 301 §7.2.8).

Initialising → boot-up frame → pre-operational; start, stop and enter pre-operational move
between pre-operational, operational and stopped; reset node and reset communication go back
through initialising. What a reset restores (the dictionary areas, the other components) is the
drive's business: `on_command` says which reset was asked for.
"""

from enum import Enum

from drivers.cia402 import objects as obj
from drivers.codec.frame import Frame
from drivers.codec.nmt import NmtCommand, NmtState, encode_heartbeat
from plant_emulator.firmware.object_dictionary import ObjectDictionary


class Reset(Enum):
    """The two NMT resets."""

    NODE = "reset node"  # application and communication objects back to their defaults
    COMMUNICATION = "reset communication"  # communication objects (0x1000–0x1FFF) only


_NEXT_STATE = {
    NmtCommand.START: NmtState.OPERATIONAL,
    NmtCommand.STOP: NmtState.STOPPED,
    NmtCommand.ENTER_PRE_OPERATIONAL: NmtState.PRE_OPERATIONAL,
}


class NmtSlave:
    """NMT state and heartbeat producer (0x1017) of one node."""

    def __init__(self, node: int, od: ObjectDictionary) -> None:
        self.node = node
        self.state = NmtState.BOOTUP  # "initialising": no boot-up frame sent yet
        self._od = od
        self._next_heartbeat: float | None = None

    @property
    def initialising(self) -> bool:
        return self.state is NmtState.BOOTUP

    def boot(self, now: float) -> Frame:
        """Finish initialising at `now` (s): enter pre-operational, return the boot-up frame."""
        self.state = NmtState.PRE_OPERATIONAL
        self._next_heartbeat = None
        self._schedule(now)
        return encode_heartbeat(self.node, NmtState.BOOTUP)

    def on_command(self, command: NmtCommand) -> Reset | None:
        """Apply a command addressed to this node; the reset it asks for, if any (the node is
        then initialising until `boot`)."""
        if command is NmtCommand.RESET_NODE:
            self.state = NmtState.BOOTUP
            return Reset.NODE
        if command is NmtCommand.RESET_COMMUNICATION:
            self.state = NmtState.BOOTUP
            return Reset.COMMUNICATION
        if not self.initialising:
            self.state = _NEXT_STATE[command]
        return None

    def poll(self, now: float) -> Frame | None:
        """The heartbeat, when one is due at `now` (s) by the period in 0x1017."""
        if self.initialising:
            return None
        self._schedule(now)
        if self._next_heartbeat is None or now < self._next_heartbeat:
            return None
        period = int(self._od.get(obj.PRODUCER_HEARTBEAT)) / 1000.0
        # Keep the cadence, but never send a backlog of heartbeats after a stall.
        self._next_heartbeat += period
        if self._next_heartbeat <= now:
            self._next_heartbeat = now + period
        return encode_heartbeat(self.node, self.state)

    def _schedule(self, now: float) -> None:
        """Follow 0x1017: off at 0, first heartbeat one period after it was switched on."""
        period_ms = int(self._od.get(obj.PRODUCER_HEARTBEAT))
        if period_ms == 0:
            self._next_heartbeat = None
        elif self._next_heartbeat is None:
            self._next_heartbeat = now + period_ms / 1000.0
