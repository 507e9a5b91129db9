"""The values every part of the bench exchanges about the three joints, in joint space.

Vectors are `Vec3` in joint order 5, 6, 7, SI units: q (rad, rad, m), q̇ (rad/s, rad/s, m/s),
q̈ (rad/s², rad/s², m/s²), τ (N·m, N·m, N). The bottom of the package: trajectories make
setpoints, the hardware makes measurements, controllers take both, and none of them needs
another for it.
"""

from dataclasses import dataclass

Vec3 = tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class Setpoint:
    """Desired joint motion at one instant: q_d, q̇_d, q̈_d."""

    q: Vec3
    dq: Vec3
    ddq: Vec3


@dataclass(frozen=True, slots=True)
class Measurement:
    """Joint position and velocity as sensed through the transmission."""

    q: Vec3
    dq: Vec3
