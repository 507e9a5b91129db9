"""The RCM's three CiA 402 drives as the control loop sees them: SI in, SI out.

ros2_control's hardware part: it owns the drive network and the transmissions, and converts
between the controller's joint quantities and the wire's units in one place.
"""

from dataclasses import dataclass

from drivers.cia402.states import PowerState
from drivers.master.drive import Identity
from drivers.master.events import NetworkEvent
from drivers.master.network import CycleResult, DriveNetwork
from rcm_hil.controllers.base import Measurement, Vec3
from rcm_hil.hardware.transmission import (
    TransmissionParams,
    counts_to_position,
    joint_torque_to_permille,
    position_to_counts,
    wire_velocity_to_joint,
)


@dataclass(frozen=True, slots=True)
class HardwareSample:
    """What one exchange brought back: the joint measurement and the network's raw result."""

    measurement: Measurement
    result: CycleResult


class Cia402System:
    """Drives of joints 5, 6, 7 behind one `DriveNetwork`."""

    def __init__(
        self,
        network: DriveNetwork,
        transmissions: tuple[TransmissionParams, TransmissionParams, TransmissionParams],
        max_permille: tuple[int, int, int],
    ) -> None:
        self.network = network
        self.transmissions = transmissions
        self.max_permille = max_permille

    def boot(self) -> tuple[Identity, ...]:
        """Boot, configure and enable every drive (BootError names the node and object)."""
        return self.network.boot()

    def exchange(self, tau: Vec3, q_demand: Vec3 | None = None) -> HardwareSample:
        """Send joint torques τ (N·m, N·m, N) for this SYNC and read back the sampled state;
        `q_demand` (rad, rad, m): where the joints should be at this SYNC, for the drives'
        following-error check (None: where they are)."""
        tx = self.transmissions
        permille = tuple(
            joint_torque_to_permille(t, p, m)
            for t, p, m in zip(tau, tx, self.max_permille, strict=True)
        )
        demands = None if q_demand is None else tuple(
            position_to_counts(q, p) for q, p in zip(q_demand, tx, strict=True))
        result = self.network.cycle(permille, demands)
        s0, s1, s2 = result.samples
        q = (
            counts_to_position(s0.position, tx[0]),
            counts_to_position(s1.position, tx[1]),
            counts_to_position(s2.position, tx[2]),
        )
        dq = (
            wire_velocity_to_joint(s0.velocity, tx[0]),
            wire_velocity_to_joint(s1.velocity, tx[1]),
            wire_velocity_to_joint(s2.velocity, tx[2]),
        )
        return HardwareSample(Measurement(q, dq), result)

    def drive_state(self, node: int) -> tuple[PowerState | None, int | None]:
        """Drive `node`'s power state and statusword as last reported (None before any).

        :raises KeyError: a node that is not one of the network's drives."""
        drive = next((d for d in self.network.drives if d.node == node), None)
        if drive is None:
            raise KeyError(f"node {node} is not one of the network's drives")
        return drive.state, drive.statusword

    def take_log(self) -> list[NetworkEvent]:
        """The events of the network's own cycles (boot, enable, stops) since the previous
        call."""
        log = self.network.log
        events = list(log)
        log.clear()
        return events

    def protective_stop(self, wait: float) -> bool:
        """Quick stop every drive, then disable; whether all confirmed within `wait` s each."""
        stopped = self.network.quick_stop_all(wait)
        return self.network.disable_all(wait) and stopped

    def shut_down(self, wait: float) -> bool:
        """The end of a normal run: zero torque, disable voltage; whether all confirmed."""
        return self.network.disable_all(wait)

    def close(self) -> None:
        """NMT stop to every drive, stop the master heartbeat, close the bus."""
        try:
            self.network.stop()
        finally:
            self.network.close()
