"""Transmission: SI ↔ wire units of CiA 402 objects 0x6064, 0x606C, 0x6071/0x6077."""

import math

import pytest

from rcm_hil.config.bench import load_bench_config
from rcm_hil.hardware.transmission import (
    TransmissionParams,
    counts_to_position,
    joint_torque_to_permille,
    motor_per_joint,
    permille_to_joint_torque,
    permille_to_motor_torque,
    wire_velocity_to_joint,
)

# The transmissions of configs/bench.yaml (joints 5, 6, 7).
J5, J6, J7 = (j.transmission for j in load_bench_config().joints)


def test_motor_to_joint_ratio():
    assert motor_per_joint(J5) == 350.0
    assert motor_per_joint(J7) == pytest.approx(132.0 * 2 * math.pi / 0.1)


def test_position_from_a_tpdo1_position_field():
    # TPDO1 bytes 0..3 = 0x6064 as little-endian i32: 00 E0 15 00 = 0x15E000 = 4096·350 counts
    counts = int.from_bytes(bytes.fromhex("00e01500"), "little", signed=True)
    assert counts == 4096 * 350
    assert counts_to_position(counts, J5) == pytest.approx(2 * math.pi)
    negative = int.from_bytes(bytes.fromhex("00f0ffff"), "little", signed=True)  # −4096
    assert counts_to_position(negative, J5) == pytest.approx(-2 * math.pi / 350)
    # joint 7: 132 motor revolutions move the carriage one lead, 0.1 m
    assert counts_to_position(4096 * 132, J7) == pytest.approx(0.1)


def test_velocity_from_the_drive_word():
    assert wire_velocity_to_joint(60, J5) == pytest.approx(2 * math.pi / 350)
    tenth = TransmissionParams(4096, 350.0, 0.0, 0.2, velocity_unit_rpm=0.1)
    assert wire_velocity_to_joint(600, tenth) == pytest.approx(2 * math.pi / 350)
    # 1320 rpm = 22 motor rev/s = 1/6 screw rev/s = 0.1/6 m/s
    assert wire_velocity_to_joint(1320, J7) == pytest.approx(0.1 / 6)


def test_torque_to_permille_as_sent_in_rpdo1():
    # 70 N·m at joint 5 = 0.2 N·m at the motor = 1000 ‰; RPDO1 bytes 2..3: E8 03
    word = joint_torque_to_permille(70.0, J5, 2000)
    assert word == 1000
    assert word.to_bytes(2, "little", signed=True) == bytes.fromhex("e803")
    assert joint_torque_to_permille(-70.0, J5, 2000).to_bytes(
        2, "little", signed=True
    ) == bytes.fromhex("18fc")


def test_permille_rounds_half_away_from_zero_and_clamps():
    quantum = 0.2 * 350 / 1000  # joint N·m per ‰
    assert joint_torque_to_permille(2.5 * quantum, J5, 2000) == 3
    assert joint_torque_to_permille(-2.5 * quantum, J5, 2000) == -3
    assert joint_torque_to_permille(2.49 * quantum, J5, 2000) == 2
    assert joint_torque_to_permille(1e6, J5, 2000) == 2000
    assert joint_torque_to_permille(-1e6, J5, 2000) == -2000
    assert joint_torque_to_permille(1e9, J5, 40000) == 32767
    with pytest.raises(ValueError, match="not finite"):
        joint_torque_to_permille(math.nan, J5, 2000)


def test_permille_back_to_torque_and_sign():
    assert permille_to_motor_torque(500, J6) == pytest.approx(0.1)
    assert permille_to_joint_torque(500, J6) == pytest.approx(0.1 * 370)
    reversed_j6 = TransmissionParams(4096, 370.0, 0.0, 0.2, sign=-1)
    assert joint_torque_to_permille(37.0, reversed_j6, 2000) == -500
    assert permille_to_joint_torque(-500, reversed_j6) == pytest.approx(37.0)
    assert counts_to_position(4096, reversed_j6) == pytest.approx(-2 * math.pi / 370)
    with pytest.raises(ValueError, match="sign"):
        TransmissionParams(4096, 370.0, 0.0, 0.2, sign=0)


def test_round_trip_is_within_half_a_quantum():
    for tau in (-33.3, -0.01, 0.0, 0.017, 12.345, 99.9):
        word = joint_torque_to_permille(tau, J5, 2000)
        assert abs(permille_to_joint_torque(word, J5) - tau) <= 0.5 * 0.2 * 350 / 1000 + 1e-12
