"""The RCM's three CiA 402 drives as the control loop sees them: SI in, SI out.

ros2_control's hardware part: it owns the drive network and the transmissions, and converts
between the controller's joint quantities and the wire's units in one place.
"""

from drivers.cia402.states import PowerState, Statusword
from drivers.master.drive import Identity
from drivers.master.events import NetworkEvent
from drivers.master.network import DriveNetwork
from rcm_hil.hardware.interface import HardwareSample
from rcm_hil.hardware.transmission import (
    TransmissionParams,
    counts_to_position,
    joint_torque_to_permille,
    permille_to_joint_torque,
    position_to_counts,
    wire_velocity_to_joint,
)
from rcm_hil.joint_values import Measurement, Vec3

BRAKE_CHECK_S = 0.2
"""After a protective stop the bench keeps SYNC going this long (s) with the drives disabled: the
drives' positions, and the recording, show whether the brakes hold the joints."""


class Cia402System:
    """Drives of joints 5, 6, 7 behind one `DriveNetwork`: the `Hardware` of every run."""

    def __init__(
        self,
        network: DriveNetwork,
        transmissions: tuple[TransmissionParams, TransmissionParams, TransmissionParams],
        max_permille: tuple[int, int, int],
    ) -> None:
        self._network = network  # nobody else's: the loop and the supervisor use the methods
        self.transmissions = transmissions
        self.max_permille = max_permille
        self.nodes = tuple(d.node for d in network.drives)
        """The drives' node ids, joint order."""
        self.stop_drift: Vec3 | None = None
        """After a protective stop: how far each joint moved during the brake check, from
        where the stop left it (rad, rad, m); None before one or when no sample came."""

    def boot(self) -> tuple[Identity, ...]:
        """Boot, configure and enable every drive (BootError names the node and object)."""
        return self._network.boot()

    def exchange(self, tau: Vec3, q_demand: Vec3 | None = None) -> HardwareSample:
        """Send joint torques τ (N·m, N·m, N) for this SYNC and read back the sampled state;
        `q_demand` (rad, rad, m): where the joints should be at this SYNC, for the drives'
        following-error check (None: where they are)."""
        tx = self.transmissions
        permille = tuple(
            joint_torque_to_permille(t, p, m)
            for t, p, m in zip(tau, tx, self.max_permille, strict=True)
        )
        demands = (
            None
            if q_demand is None
            else tuple(position_to_counts(q, p) for q, p in zip(q_demand, tx, strict=True))
        )
        result = self._network.cycle(permille, demands)
        s0, s1, s2 = result.samples
        tau_actual = (
            permille_to_joint_torque(s0.torque, tx[0]),
            permille_to_joint_torque(s1.torque, tx[1]),
            permille_to_joint_torque(s2.torque, tx[2]),
        )
        limited = tuple(
            bool((s.statusword or 0) & Statusword.INTERNAL_LIMIT) for s in result.samples
        )
        return HardwareSample(
            result.index,
            self._measurement(
                ((s0.position, s0.velocity), (s1.position, s1.velocity), (s2.position, s2.velocity))
            ),
            tau_actual,
            limited,  # type: ignore[arg-type]
            (s0.misses, s1.misses, s2.misses),
            result.latency,
            len(result.missing),
            len(result.late),
            result.events,
        )

    @property
    def cycles(self) -> int:
        """SYNC cycles the network has run, boot and enable included: the newest cycle's bench
        time is (cycles − 1) · period."""
        return self._network.cycles

    @property
    def periodic_sync(self) -> bool:
        """Whether the bus sends the SYNC itself (the loop waits for it in `exchange`)."""
        return self._network.periodic_sync

    def sync_overdue(self) -> bool:
        """With the bus's SYNC: whether one came before this cycle's RPDOs were sent."""
        return self._network.sync_overdue()

    @property
    def sync_times(self) -> list[float]:
        """With the bus's SYNC: the monotonic time (s) each was seen."""
        return self._network.sync_times

    def measurement(self) -> Measurement:
        """The joints as the newest TPDO1s left them, without a cycle (q rad, rad, m; q̇
        rad/s, rad/s, m/s): where they are after the enable cycles."""
        return self._measurement(self._network.latest())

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

    def drive_state(self, node: int) -> tuple[PowerState | None, int | None]:
        """Drive `node`'s power state and statusword as last reported (None before any).

        :raises KeyError: a node that is not one of the network's drives."""
        drive = next((d for d in self._network.drives if d.node == node), None)
        if drive is None:
            raise KeyError(f"node {node} is not one of the network's drives")
        return drive.state, drive.statusword

    def take_log(self) -> list[NetworkEvent]:
        """The events of the network's own cycles (boot, enable, stops) since the previous
        call."""
        log = self._network.log
        events = list(log)
        log.clear()
        return events

    def protective_stop(self, wait: float, check: float = BRAKE_CHECK_S) -> bool:
        """Quick stop every drive, wait for the brakes to close (network.quick_stop_all), then
        disable; whether all confirmed within `wait` s each. Then `check` s of cycles with
        the drives disabled measure `stop_drift`."""
        stopped = self._network.quick_stop_all(wait)
        disabled = self._network.disable_all(wait)
        results = self._network.idle(round(check / self._network.period), check + wait)
        fresh = [r for r in results if not r.missing]
        if fresh:
            tx = self.transmissions
            first = [
                counts_to_position(s.position, p) for s, p in zip(fresh[0].samples, tx, strict=True)
            ]
            drift = [0.0, 0.0, 0.0]
            for result in fresh[1:]:
                for j, (sample, p) in enumerate(zip(result.samples, tx, strict=True)):
                    drift[j] = max(drift[j], abs(counts_to_position(sample.position, p) - first[j]))
            self.stop_drift = (drift[0], drift[1], drift[2])
        return disabled and stopped

    def describe_stop_drift(self) -> str | None:
        """`stop_drift` in words, for /events; None without one."""
        if self.stop_drift is None:
            return None
        d5, d6, d7 = self.stop_drift
        return (
            f"after the protective stop, with the drives disabled, the joints moved "
            f"{d5:.2e} rad, {d6:.2e} rad, {d7:.2e} m (joints 5, 6, 7)"
        )

    def shut_down(self, wait: float) -> bool:
        """The end of a normal run: zero torque, disable voltage; whether all confirmed."""
        return self._network.disable_all(wait)

    def give_up(self) -> None:
        """The drives' side is gone (the emulator process lost): from now on a cycle waits for
        nothing, so that the stop that follows takes its own time (network.give_up). Any
        thread may call it."""
        self._network.give_up()

    def close(self) -> None:
        """NMT stop to every drive, stop the master heartbeat, close the bus."""
        try:
            self._network.stop()
        finally:
            self._network.close()
