"""What a real drive measures: encoder counts, its velocity estimate, torque actual.

The encoder counts edges on the motor shaft: count = ⌊θ_m·cpr / 2π⌋, unwrapped, zero at θ_m = 0.
The drive's velocity is the count difference over its sampling period (here: one control
period), scaled to rad/s and passed through a first-order filter — as EPOS-class drives do —
so it carries both the quantisation and the lag of a real velocity actual value.
"""

import math
from dataclasses import dataclass

from plant_emulator.params import EncoderParams, Vec3


@dataclass(frozen=True, slots=True)
class Sensors:
    """The drive-side measurements at one sample instant (motor side, as on the wire)."""

    encoder_counts: tuple[int, int, int]
    """Unwrapped encoder position, counts."""
    motor_velocity: Vec3
    """Velocity as the drive measures it, motor rad/s."""
    motor_torque: Vec3
    """Torque actual from the current loop, motor N·m."""


def encoder_count(angle: float, encoder: EncoderParams) -> int:
    """Unwrapped count of an incremental encoder at a motor angle (rad)."""
    return math.floor(angle * encoder.counts_per_rev / (2.0 * math.pi))


def measured_velocity(
    previous_estimate: float,
    count_now: int,
    count_before: int,
    encoder: EncoderParams,
    period: float,
    filter_time_constant: float,
) -> float:
    """The drive's velocity estimate, motor rad/s, after one sampling period (s)."""
    raw = (count_now - count_before) * 2.0 * math.pi / (encoder.counts_per_rev * period)
    if filter_time_constant == 0.0:
        return raw
    gain = 1.0 - math.exp(-period / filter_time_constant)
    return previous_estimate + gain * (raw - previous_estimate)
