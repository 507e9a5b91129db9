"""SI joint quantities ↔ the drive's wire units, per joint (the controller side's only such code).

Wire units (CiA 402, docs/rcm_model.md): position 0x6064 in encoder counts of the motor,
velocity 0x606C in `velocity_unit_rpm` motor rpm per unit, torque 0x6071/0x6077 in ‰ of the
rated motor torque 0x6076. The motor-to-joint ratio N is η (motor rad per joint rad) for a
rotary joint and η·2π/lead (motor rad per joint metre) for the prismatic joint. `sign` = −1
when the motor's positive direction is the joint's negative one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from bench_common.config_fields import field_doc

_INT16_MAX = 32767


@dataclass(frozen=True, slots=True)
class TransmissionParams:
    """Encoder, gear, screw and drive scaling of one joint."""

    counts_per_rev: int = field(
        metadata=field_doc("encoder counts per motor revolution (after quadrature), 1", 1)
    )
    ratio: float = field(metadata=field_doc("reduction ratio η, motor rev per output rev", 1e-9))
    lead: float = field(
        metadata=field_doc("joint travel per output revolution, m; 0 for a rotary joint", 0.0)
    )
    rated_torque: float = field(
        metadata=field_doc("rated motor torque 0x6076 (the 1000 ‰ of torque objects), N·m", 1e-12)
    )
    velocity_unit_rpm: float = field(
        default=1.0, metadata=field_doc("motor rpm per unit of 0x606C", 1e-12)
    )
    sign: int = field(
        default=1, metadata=field_doc("+1, or −1 when motor and joint directions are opposite")
    )

    def __post_init__(self) -> None:
        if self.sign not in (1, -1):
            raise ValueError(f"sign must be +1 or -1, got {self.sign}")


def motor_per_joint(p: TransmissionParams) -> float:
    """N: motor rad per joint rad (rotary) or per joint m (prismatic)."""
    if p.lead == 0.0:
        return p.ratio
    return p.ratio * 2.0 * math.pi / p.lead


def counts_to_position(counts: int, p: TransmissionParams) -> float:
    """Joint position (rad or m) from the motor encoder count 0x6064."""
    return p.sign * counts * 2.0 * math.pi / (p.counts_per_rev * motor_per_joint(p))


def position_to_counts(q: float, p: TransmissionParams) -> int:
    """The motor encoder count 0x6064 at joint position q (rad or m), unwrapped."""
    return round(p.sign * q * p.counts_per_rev * motor_per_joint(p) / (2.0 * math.pi))


def wire_velocity_to_joint(value: int, p: TransmissionParams) -> float:
    """Joint velocity (rad/s or m/s) from the drive's velocity actual 0x606C."""
    motor_rad_per_s = value * p.velocity_unit_rpm * 2.0 * math.pi / 60.0
    return p.sign * motor_rad_per_s / motor_per_joint(p)


def joint_torque_to_permille(tau: float, p: TransmissionParams, max_permille: int) -> int:
    """Target torque 0x6071 (‰ of rated, int16) for joint torque τ (N·m or N).

    Rounded half away from zero (symmetric for ±τ) and clamped to ±max_permille (0x6072) and
    to the int16 range.
    """
    permille = p.sign * tau / motor_per_joint(p) / p.rated_torque * 1000.0
    limit = min(abs(max_permille), _INT16_MAX)
    if not math.isfinite(permille):
        raise ValueError(f"joint torque {tau!r} is not finite")
    rounded = int(math.copysign(math.floor(abs(permille) + 0.5), permille))
    return max(-limit, min(limit, rounded))


def permille_to_motor_torque(permille: int, p: TransmissionParams) -> float:
    """Motor torque (N·m, motor direction) that ‰ of rated torque stands for."""
    return permille * p.rated_torque / 1000.0


def permille_to_joint_torque(permille: int, p: TransmissionParams) -> float:
    """Joint torque (N·m or N) that a torque object in ‰ of rated torque stands for."""
    return p.sign * permille_to_motor_torque(permille, p) * motor_per_joint(p)
