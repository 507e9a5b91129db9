"""What the control loop and the supervisor drive: the hardware interface (ros2_control's
SystemInterface, its read/write and its state interfaces).

`Cia402System` implements it over a `DriveNetwork`, whatever carries the network's frames:
the bench's virtual bus to an emulator process, a real CAN bus, or the in-process port pair of
:mod:`rcm_hil.hardware.in_process` (the mock hardware of a campaign's in-process runs). The
loop and the supervisor reach the drives, their states and events only through these methods
and `HardwareSample`: never the network, its drives or its raw cycle results.
"""

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

from drivers.cia402.states import PowerState
from drivers.master.drive import Identity
from drivers.master.events import NetworkEvent
from rcm_hil.joint_values import Measurement, Vec3


@dataclass(frozen=True, slots=True)
class HardwareSample:
    """What one exchange brought back, per joint in joint order 5, 6, 7.

    `cycle`: the SYNC number of the exchange (1 for the run's first, boot and enable
    included): its bench time is (cycle − 1) · period. `tau_actual`: the torque the drives
    report (torque actual 0x6077 through the transmissions: N·m, N·m, N); `torque_limited`:
    whether the drive limits its torque (statusword bit 11, internal limit active); `misses`:
    cycles in a row in which no TPDO1 of the drive came at all. `latency`: s from the SYNC to
    the last TPDO1, None when one is missing; `missing`: the drives whose TPDO1 was not in by
    this cycle's deadline, `late`: those whose previous TPDO1 came after its deadline (counts).
    `events`: what the network saw since the previous exchange."""

    cycle: int
    measurement: Measurement
    tau_actual: Vec3
    torque_limited: tuple[bool, bool, bool]
    misses: tuple[int, int, int]
    latency: float | None
    missing: int
    late: int
    events: tuple[NetworkEvent, ...]


@runtime_checkable
class Hardware(Protocol):
    """The drives of joints 5, 6, 7 as the loop and the supervisor see them: SI in, SI out."""

    def boot(self) -> tuple[Identity, ...]:
        """Boot, configure and enable every drive (BootError names the node and object)."""
        ...

    def exchange(self, tau: Vec3, q_demand: Vec3 | None = None) -> HardwareSample:
        """Send joint torques τ (N·m, N·m, N) for this SYNC and read back the sampled state;
        `q_demand` (rad, rad, m): where the joints should be at this SYNC."""
        ...

    @property
    def nodes(self) -> tuple[int, int, int]:
        """The drives' node ids, joint order."""
        ...

    @property
    def cycles(self) -> int:
        """SYNC cycles run so far, boot and enable included."""
        ...

    def measurement(self) -> Measurement:
        """The joints as the newest sample left them, without a cycle (rad, rad, m; rad/s,
        rad/s, m/s)."""
        ...

    def drive_state(self, node: int) -> tuple[PowerState | None, int | None]:
        """Drive `node`'s power state and statusword as last reported (None before any)."""
        ...

    def take_log(self) -> list[NetworkEvent]:
        """The events of the cycles the hardware ran itself (boot, enable, stops) since the
        previous call."""
        ...

    @property
    def periodic_sync(self) -> bool:
        """Whether the bus sends the SYNC itself (`exchange` waits for it)."""
        ...

    def sync_overdue(self) -> bool:
        """With the bus's SYNC: whether one came before this cycle's commands were sent."""
        ...

    @property
    def sync_times(self) -> list[float]:
        """With the bus's SYNC: the monotonic time (s) each was seen."""
        ...

    def protective_stop(self, wait: float) -> bool:
        """Quick stop every drive, then disable; whether all confirmed within `wait` s each."""
        ...

    def describe_stop_drift(self) -> str | None:
        """How far the joints moved with the drives disabled after a protective stop, in
        words; None without one."""
        ...

    def shut_down(self, wait: float) -> bool:
        """Zero torque, disable voltage; whether all confirmed within `wait` s."""
        ...

    def give_up(self) -> None:
        """The drives' side is gone: wait for nothing from now on. Any thread may call it."""
        ...

    def close(self) -> None:
        """Stop the drives' communication and release the bus."""
        ...
