"""What the control loop drives: the hardware interface (ros2_control's SystemInterface).

`Cia402System` implements it over a `DriveNetwork`, whatever carries the network's frames:
the bench's virtual bus to an emulator process, a real CAN bus, or the in-process port pair of
:mod:`rcm_hil.hardware.in_process` (the mock hardware of a campaign's in-process runs). The
loop and the supervisor reach the drives through these methods only.
"""

from typing import Protocol, runtime_checkable

from drivers.cia402.states import PowerState
from drivers.master.drive import Identity
from drivers.master.events import NetworkEvent
from rcm_hil.hardware.cia402_system import HardwareSample
from rcm_hil.joint_values import Measurement, Vec3


@runtime_checkable
class Hardware(Protocol):
    """The drives of joints 5, 6, 7 as the loop sees them: SI in, SI out."""

    def boot(self) -> tuple[Identity, ...]:
        """Boot, configure and enable every drive (BootError names the node and object)."""
        ...

    def exchange(self, tau: Vec3, q_demand: Vec3 | None = None) -> HardwareSample:
        """Send joint torques τ (N·m, N·m, N) for this SYNC and read back the sampled state;
        `q_demand` (rad, rad, m): where the joints should be at this SYNC."""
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

    def protective_stop(self, wait: float) -> bool:
        """Quick stop every drive, then disable; whether all confirmed within `wait` s each."""
        ...

    def shut_down(self, wait: float) -> bool:
        """Zero torque, disable voltage; whether all confirmed within `wait` s."""
        ...

    def close(self) -> None:
        """Stop the drives' communication and release the bus."""
        ...
