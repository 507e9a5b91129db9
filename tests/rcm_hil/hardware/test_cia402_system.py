"""Cia402System.exchange: joint torques → ‰ per drive, counts and velocity units → SI."""

import math

import pytest

from drivers.cia402.states import PowerState
from drivers.master.events import BootUp
from drivers.master.network import CycleResult, DriveSample
from rcm_hil.config.bench import load_bench_config
from rcm_hil.hardware.cia402_system import Cia402System
from rcm_hil.hardware.transmission import TransmissionParams

MAX_PERMILLE = (2000, 2000, 1500)
NODES = (5, 6, 7)
# The transmissions of configs/bench.yaml (joints 5, 6, 7).
TRANSMISSIONS = tuple(j.transmission for j in load_bench_config().joints)


class FakeDrive:
    def __init__(self, node: int) -> None:
        self.node = node


class FakeNetwork:
    """Records the ‰ it is sent and answers with the scripted wire values (counts, rpm units)."""

    def __init__(
        self,
        positions=(0, 0, 0),
        velocities=(0, 0, 0),
        torques=(0, 0, 0),
        statuswords=(0x0237,) * 3,
        misses=(0, 0, 0),
        result: dict | None = None,  # the cycle's latency, missing, late, events
    ) -> None:
        self.drives = tuple(FakeDrive(n) for n in NODES)
        self.misses = misses
        self.scripted = result or {"latency": 1e-4, "missing": (), "late": (), "events": ()}
        self.sent: list[tuple[int, ...]] = []
        self.demands: list[tuple[int, ...] | None] = []
        self.positions, self.velocities = positions, velocities
        self.torques, self.statuswords = torques, statuswords
        self.result: CycleResult | None = None

    def cycle(self, torques, demands=None):
        self.sent.append(tuple(torques))
        self.demands.append(demands)
        samples = tuple(
            DriveSample(node, p, v, t, w, PowerState.OPERATION_ENABLED, 0x000F, m == 0, m)
            for node, p, v, t, w, m in zip(
                NODES,
                self.positions,
                self.velocities,
                self.torques,
                self.statuswords,
                self.misses,
                strict=True,
            )
        )
        # the network's cycles count boot and enable too: 36 before the first exchange here
        self.result = CycleResult(
            index=len(self.sent) + 36, sync_time=0.0, samples=samples, **self.scripted
        )
        return self.result


def system(network: FakeNetwork, transmissions=None) -> Cia402System:
    return Cia402System(network, transmissions or TRANSMISSIONS, MAX_PERMILLE)


def test_joint_torques_become_rounded_permille_of_rated_motor_torque():
    network = FakeNetwork()
    # ‰ = τ / N / rated · 1000 with N = 350, 370 (rotary) and 132·2π/0.1 m (joint 7):
    # 1 N·m → 14.29 ‰; −2 N·m → −27.03 ‰; 100 N → 241.1 ‰.
    system(network).exchange((1.0, -2.0, 100.0))
    assert network.sent == [(14, -27, 241)]


def test_rounding_is_half_away_from_zero_for_both_signs():
    # A direct drive (η = 1) on 1 N·m rated: τ in mN·m is ‰, and 2.5 ‰, 0.5 ‰ are exact halves
    # (round-half-even would give 2, −2, 0).
    direct = TransmissionParams(counts_per_rev=4096, ratio=1.0, lead=0.0, rated_torque=1.0)
    network = FakeNetwork()
    system(network, (direct, direct, direct)).exchange((0.0025, -0.0025, 0.0005))
    assert network.sent == [(3, -3, 1)]


def test_torques_are_clamped_to_each_drives_max_permille():
    network = FakeNetwork()
    system(network).exchange((1000.0, -1000.0, 1e4))
    assert network.sent == [(2000, -2000, 1500)]


def test_wire_position_and_velocity_become_joint_si():
    # Joint 5: 4096·350 counts are one joint turn; a quarter turn is π/2 rad.
    # Joint 6: −4096·370/8 counts are −π/4 rad.  Joint 7: 4096·132 counts are 0.1 m (the lead).
    # Velocity: 350 motor rpm is 1 joint rpm (2π/60 rad/s); 132·60 rpm is 0.1 m/s on joint 7.
    network = FakeNetwork(
        positions=(4096 * 350 // 4, -4096 * 370 // 8, 4096 * 132),
        velocities=(350, -740, 132 * 60),
    )
    sample = system(network).exchange((0.0, 0.0, 0.0))
    assert sample.measurement.q == pytest.approx((math.pi / 2, -math.pi / 4, 0.1), rel=1e-12)
    assert sample.measurement.dq == pytest.approx(
        (2 * math.pi / 60, -2 * 2 * math.pi / 60, 0.1), rel=1e-12
    )


def test_the_sample_carries_the_cycles_number_timing_losses_and_events():
    boot_up = BootUp(6, 1.5)
    network = FakeNetwork(
        misses=(0, 3, 0),
        result={"latency": None, "missing": (6,), "late": (5, 7), "events": (boot_up,)},
    )
    sys_ = system(network)
    assert sys_.nodes == NODES
    sample = sys_.exchange((0.0, 0.0, 0.0))
    assert sample.cycle == 37  # the network's SYNC number, not the loop's count
    assert sample.misses == (0, 3, 0)
    assert (sample.latency, sample.missing, sample.late) == (None, 1, 2)
    assert sample.events == (boot_up,)


def test_torque_actual_becomes_joint_torque_through_the_transmission():
    # joint = ‰ · rated / 1000 · N: 500 ‰ of 0.2 N·m through 350 is 35 N·m; −250 ‰ through 370
    # is −18.5 N·m; 100 ‰ of 0.05 N·m through 132·2π/0.1 m is 5 mN·m · 8293.8 /m = 41.469 N.
    network = FakeNetwork(torques=(500, -250, 100))
    sample = system(network).exchange((0.0, 0.0, 0.0))
    assert sample.tau_actual == pytest.approx(
        (35.0, -18.5, 0.005 * 132 * 2 * math.pi / 0.1), rel=1e-12
    )
    assert sample.torque_limited == (False, False, False)


def test_statusword_bit_11_is_a_drive_limiting_its_torque():
    network = FakeNetwork(statuswords=(0x0237, 0x0A37, 0x1237))  # node 6: bit 11 (and bit 9)
    assert system(network).exchange((0.0, 0.0, 0.0)).torque_limited == (False, True, False)


def test_position_demands_become_encoder_counts_and_none_stays_none():
    network = FakeNetwork()
    sys_ = system(network)
    sys_.exchange((0.0, 0.0, 0.0))
    # counts = q · 4096 · N / 2π with N = 350, 370 and 132·2π/0.1 m: 0.1 rad → 22,816.5;
    # −0.05 rad → −12,060.1; 0.1 m → 540,672 (132 motor rev per 0.1 m, 4096 counts each).
    sys_.exchange((0.0, 0.0, 0.0), (0.1, -0.05, 0.1))
    assert network.demands == [None, (22816, -12060, 540672)]


def test_a_reversed_motor_flips_torque_position_and_velocity():
    base = TRANSMISSIONS
    flipped = TransmissionParams(
        counts_per_rev=4096, ratio=350.0, lead=0.0, rated_torque=0.2, sign=-1
    )
    network = FakeNetwork(positions=(4096 * 350 // 4, 0, 0), velocities=(350, 0, 0))
    sample = system(network, (flipped, base[1], base[2])).exchange((1.0, 0.0, 0.0))
    assert network.sent == [(-14, 0, 0)]
    assert sample.tau_actual == (0.0, 0.0, 0.0)
    network.torques = (-14, 0, 0)  # the drive reports what it was sent: 1 N·m at the joint
    assert system(network, (flipped, base[1], base[2])).exchange((0.0, 0.0, 0.0)).tau_actual[
        0
    ] == pytest.approx(14 * 0.2 / 1000 * 350)
    assert sample.measurement.q[0] == pytest.approx(-math.pi / 2, rel=1e-12)
    assert sample.measurement.dq[0] == pytest.approx(-2 * math.pi / 60, rel=1e-12)


def test_a_non_finite_torque_never_reaches_the_network():
    network = FakeNetwork()
    with pytest.raises(ValueError, match="not finite"):
        system(network).exchange((0.0, math.nan, 0.0))
    assert network.sent == []
