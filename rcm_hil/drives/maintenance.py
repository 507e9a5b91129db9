"""What the maintenance commands change on a drive: an object written, a fault reset, an NMT
command. On hardware the CLI asks for --allow-hardware before any of these.
"""

import time
from dataclasses import dataclass

from drivers.cia402 import objects as od
from drivers.cia402.states import Controlword, PowerState, decode_statusword
from drivers.codec.nmt import NmtCommand
from drivers.master.profile import DriveProfile
from rcm_hil.drives.session import DriveBus

BOOT_TIMEOUT_S = 2.0
_POLL_S = 0.01


@dataclass(frozen=True, slots=True)
class FaultReset:
    """How a fault reset went: the state before and after, and every controlword written."""

    node: int
    before: str | None  # power state
    error_code: int  # 0x603F before the reset
    reset_communication: bool  # the profile's quirk sent NMT reset communication first
    controlwords: tuple[int, ...]  # written to 0x6040, in order
    after: str | None

    @property
    def cleared(self) -> bool:
        return self.before == PowerState.FAULT.value and self.after != PowerState.FAULT.value

    def to_json(self) -> dict[str, object]:
        return {
            "node": self.node,
            "before": self.before,
            "error_code": self.error_code,
            "reset_communication": self.reset_communication,
            "controlwords": list(self.controlwords),
            "after": self.after,
            "cleared": self.cleared,
        }


def _state(bus: DriveBus, node: int) -> PowerState | None:
    return decode_statusword(bus.sdo(node).read_u16(od.STATUSWORD, 0))


def _name(state: PowerState | None) -> str | None:
    return state.value if state is not None else None


def fault_reset(bus: DriveBus, node: int, profile: DriveProfile, wait: float = 1.0) -> FaultReset:
    """Reset the fault of `node`: one rising edge of controlword bit 7, every other bit as the
    drive had it, then bit 7 back down (CiA 402 transition 15). A drive not in fault gets
    nothing. The profile's quirk may ask for NMT reset communication first (EPOS4 after a
    communication fault). Raises SdoError when the drive does not answer."""
    client = bus.sdo(node)
    before = _state(bus, node)
    if before is not PowerState.FAULT:
        return FaultReset(node, _name(before), 0, False, (), _name(before))
    code = client.read_u16(od.ERROR_CODE, 0)
    resets = profile.resets_communication_before_fault_reset(code)
    if resets:
        since = time.monotonic()
        bus.nmt.reset_communication(node)
        bus.await_boot_up(node, since, BOOT_TIMEOUT_S)
    word = client.read_u16(od.CONTROLWORD, 0)
    low, high = word & ~Controlword.FAULT_RESET, word | Controlword.FAULT_RESET
    # Bit 7 already high would give no edge: lowered first (bit 7 alone changes either way).
    written = (low, high, low) if word & Controlword.FAULT_RESET else (high, low)
    for value in written:
        client.write_u16(od.CONTROLWORD, 0, value)
    deadline = time.monotonic() + wait
    after = _state(bus, node)
    while after is PowerState.FAULT and time.monotonic() < deadline:
        time.sleep(_POLL_S)
        after = _state(bus, node)
    return FaultReset(node, _name(before), code, resets, written, _name(after))


NMT_COMMANDS = {
    "start": NmtCommand.START,
    "stop": NmtCommand.STOP,
    "pre-operational": NmtCommand.ENTER_PRE_OPERATIONAL,
    "reset-node": NmtCommand.RESET_NODE,
    "reset-communication": NmtCommand.RESET_COMMUNICATION,
}
_RESETS = (NmtCommand.RESET_NODE, NmtCommand.RESET_COMMUNICATION)


@dataclass(frozen=True, slots=True)
class NmtResult:
    """An NMT command sent to a node and, for a reset, whether its boot-up came."""

    node: int
    command: str
    booted: bool | None  # None: not a reset

    def to_json(self) -> dict[str, object]:
        return {"node": self.node, "command": self.command, "booted": self.booted}


def nmt(bus: DriveBus, command: str, node: int, timeout: float = BOOT_TIMEOUT_S) -> NmtResult:
    """Send NMT `command` (a key of NMT_COMMANDS) to `node`; a reset waits for the boot-up."""
    code = NMT_COMMANDS[command]
    since = time.monotonic()
    bus.nmt.command(code, node)
    booted = bus.await_boot_up(node, since, timeout) if code in _RESETS else None
    return NmtResult(node, command, booted)
