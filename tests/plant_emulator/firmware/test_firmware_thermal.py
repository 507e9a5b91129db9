"""The drive's I²t thermal model and its over-temperature fault (EMCY 0x4210)."""

import math

import pytest
from firmware_helpers import booted_drive, enable, nmt, remap_bench_pdos

from drivers.cia402.states import PowerState, decode_statusword
from drivers.codec.emcy import decode_emcy
from drivers.codec.nmt import NmtCommand
from plant_emulator.firmware.drive import AxisSensors
from plant_emulator.firmware.thermal import ThermalModel


def test_the_rated_torque_held_forever_heats_the_motor_to_its_limit_and_not_past_it():
    model = ThermalModel(time_constant_s=20.0, limit=1.0)
    assert not any(model.step(1.0, 0.001) for _ in range(200_000))  # 200 s: 10 τ
    assert model.load == pytest.approx(1.0, abs=1e-4)


def test_twice_the_rated_torque_passes_the_limit_after_tau_ln_4_3():
    model = ThermalModel(time_constant_s=20.0, limit=1.0)
    steps = next(k for k in range(1, 100_000) if model.step(2.0, 0.001))
    assert steps * 0.001 == pytest.approx(20.0 * math.log(4 / 3), abs=0.001)  # 5.754 s


def test_a_motor_cools_back_towards_ambient_without_torque():
    model = ThermalModel(time_constant_s=1.0, limit=1.0)
    model.step(1.5, 1.0)
    hot = model.load
    model.step(0.0, 1.0)
    assert model.load == pytest.approx(hot / math.e)


def test_an_overheated_drive_faults_with_emcy_0x4210():
    drive = booted_drive(thermal_time_constant_s=0.1)
    remap_bench_pdos(drive)
    nmt(drive, NmtCommand.START)
    enable(drive)
    twice_rated = AxisSensors(0, 0.0, 2 * 0.2)  # N·m, the drive's rated torque is 0.2 N·m
    codes, k = [], 0
    while not codes and k < 1000:
        frames = drive.on_sync(k * 0.001, twice_rated)
        codes = [decode_emcy(f)[1].code for f in frames if f.can_id == 0x085]
        k += 1
    assert codes == [0x4210]
    assert (k - 1) * 0.001 == pytest.approx(0.1 * math.log(4 / 3), abs=0.0015)  # 28.8 ms
    assert decode_statusword(int(drive.od.get(0x6041))) in (
        PowerState.FAULT_REACTION_ACTIVE,
        PowerState.FAULT,
    )
