"""The RCM's three CiA 402 drives as the control loop sees them: SI in, SI out.

ros2_control's hardware part: it owns the drive network and the transmissions, and converts
between the controller's joint quantities and the wire's units in one place.
"""

from dataclasses import dataclass

from drivers.cia402.states import Statusword
from drivers.master.drive import Identity
from drivers.master.network import CycleResult, DriveNetwork
from rcm_hil.controllers.base import Measurement, Vec3
from rcm_hil.hardware.transmission import (
    TransmissionParams,
    counts_to_position,
    joint_torque_to_permille,
    permille_to_joint_torque,
    position_to_counts,
    wire_velocity_to_joint,
)


@dataclass(frozen=True, slots=True)
class HardwareSample:
    """What one exchange brought back: the joint measurement, the torque the drives report
    (torque actual 0x6077 through the transmissions: N·m, N·m, N), per joint whether its drive
    limits its torque (statusword bit 11, internal limit active), and the network's raw
    result."""

    measurement: Measurement
    result: CycleResult
    tau_actual: Vec3
    torque_limited: tuple[bool, bool, bool]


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
        tau_actual = (
            permille_to_joint_torque(s0.torque, tx[0]),
            permille_to_joint_torque(s1.torque, tx[1]),
            permille_to_joint_torque(s2.torque, tx[2]),
        )
        limited = tuple(bool((s.statusword or 0) & Statusword.INTERNAL_LIMIT)
                        for s in result.samples)
        return HardwareSample(
            self._measurement(((s0.position, s0.velocity), (s1.position, s1.velocity),
                               (s2.position, s2.velocity))),
            result, tau_actual, limited)  # type: ignore[arg-type]

    def measurement(self) -> Measurement:
        """The joints as the newest TPDO1s left them, without a cycle (q rad, rad, m; q̇
        rad/s, rad/s, m/s): where they are after the enable cycles."""
        return self._measurement(self.network.latest())

    def _measurement(self, wire: tuple[tuple[int, int], ...]) -> Measurement:
        tx = self.transmissions
        (p0, v0), (p1, v1), (p2, v2) = wire
        q = (
            counts_to_position(p0, tx[0]),
            counts_to_position(p1, tx[1]),
            counts_to_position(p2, tx[2]),
        )
        dq = (
            wire_velocity_to_joint(v0, tx[0]),
            wire_velocity_to_joint(v1, tx[1]),
            wire_velocity_to_joint(v2, tx[2]),
        )
        return Measurement(q, dq)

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
