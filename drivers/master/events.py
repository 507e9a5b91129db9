"""What the drive network reports between cycles: every event is a frozen value with the
monotonic time (s) it was seen and a `describe()` for the log."""

from dataclasses import dataclass

from drivers.cia402.states import PowerState
from drivers.codec.emcy import Emcy
from drivers.codec.frame import Frame
from drivers.codec.nmt import NmtState
from drivers.transport.can_port import BusError, BusErrorKind
from drivers.transport.faults import InjectedFault


@dataclass(frozen=True, slots=True)
class HeartbeatSeen:
    """A heartbeat whose NMT state differs from the previous one of that node."""

    node: int
    state: NmtState
    time: float  # monotonic s

    def describe(self) -> str:
        return f"node {self.node}: NMT state {self.state.name.lower()}"


@dataclass(frozen=True, slots=True)
class BootUp:
    """A boot-up message; outside boot it means the drive reset on its own."""

    node: int
    time: float  # monotonic s

    def describe(self) -> str:
        return f"node {self.node}: boot-up"


@dataclass(frozen=True, slots=True)
class HeartbeatLost:
    """No heartbeat from a watched node for longer than its loss timeout (latched once)."""

    node: int
    silence: float  # s since the last heartbeat
    time: float  # monotonic s

    def describe(self) -> str:
        return f"node {self.node}: heartbeat lost ({self.silence * 1e3:.0f} ms silent)"


@dataclass(frozen=True, slots=True)
class BootTimeout:
    """No boot-up message from a node within its boot timeout (latched once)."""

    node: int
    timeout: float  # s
    time: float  # monotonic s

    def describe(self) -> str:
        return f"node {self.node}: no boot-up within {self.timeout:g} s"


HeartbeatEvent = HeartbeatSeen | BootUp | HeartbeatLost | BootTimeout


@dataclass(frozen=True, slots=True)
class EmcyReceived:
    """An emergency message of a drive, decoded."""

    node: int
    emcy: Emcy
    time: float  # monotonic s

    def describe(self) -> str:
        return f"node {self.node}: {self.emcy.describe()}"


@dataclass(frozen=True, slots=True)
class BusErrorSeen:
    """An error frame of the CAN controller (bus-off, error passive …)."""

    error: BusError
    time: float  # monotonic s

    @property
    def bus_off(self) -> bool:
        """The controller went bus-off: nothing it sends reaches the drives."""
        return self.error.kind is BusErrorKind.BUS_OFF

    @property
    def send_failed(self) -> bool:
        """The bus refused a frame (bus-off, link down): a command did not go out."""
        return self.error.kind is BusErrorKind.SEND_FAILED

    def describe(self) -> str:
        if self.error.detail:
            return f"CAN {self.error.kind.value}: {self.error.detail}"
        return f"CAN {self.error.kind.value} (class 0x{self.error.error_class:X})"


@dataclass(frozen=True, slots=True)
class PowerStateChanged:
    """A drive's statusword reports a new CiA 402 power state (None: a code no state has)."""

    node: int
    previous: PowerState | None
    state: PowerState | None
    time: float  # monotonic s

    def describe(self) -> str:
        def name(s: PowerState | None) -> str:
            return s.value if s else "unknown"

        return f"node {self.node}: {name(self.previous)} -> {name(self.state)}"


@dataclass(frozen=True, slots=True)
class LeftOperation:
    """A drive left operation enabled without being asked (fault, its own heartbeat or SYNC
    reaction …): the master now commands quick stop and never re-enables on its own."""

    node: int
    state: PowerState | None
    time: float  # monotonic s

    def describe(self) -> str:
        state = self.state.value if self.state else "unknown state"
        return f"node {self.node}: left operation enabled unrequested ({state})"


@dataclass(frozen=True, slots=True)
class BadFrame:
    """A frame on a drive's COB-ID that cannot be what the COB-ID says (wrong DLC …): counted,
    not interpreted."""

    frame: Frame
    reason: str
    time: float  # monotonic s

    def describe(self) -> str:
        return f"bad frame 0x{self.frame.can_id:03X}#{self.frame.data.hex().upper()}: {self.reason}"


@dataclass(frozen=True, slots=True)
class FaultInjected:
    """A fault the bus injected into a frame this master sent (a fault plan of the virtual
    bus, to test the bench): recorded, never a cause of its own."""

    fault: InjectedFault
    cycle: int  # the network's cycle (SYNC number) whose burst the frame was in
    time: float  # monotonic s

    def describe(self) -> str:
        return f"{self.fault.describe()}, controller → drives"


NetworkEvent = (
    HeartbeatEvent
    | EmcyReceived
    | BusErrorSeen
    | PowerStateChanged
    | LeftOperation
    | BadFrame
    | FaultInjected
)
