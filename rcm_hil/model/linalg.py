"""3×3 matrices of joint 3-vectors (`Vec3`, :mod:`rcm_hil.joint_values`) as plain float
tuples, and the check that makes a 3-vector.

The controller's hot path works on three joints; at this size tuple arithmetic is faster in
CPython than numpy's per-call overhead (measured in ``benchmarks/control.py``), and the
closed-form model writes its few products out, so no generic vector algebra is needed here.
"""

from __future__ import annotations

from rcm_hil.joint_values import Vec3

Mat3 = tuple[Vec3, Vec3, Vec3]

ZERO3: Vec3 = (0.0, 0.0, 0.0)


def as_vec3(name: str, value: tuple[float, ...]) -> Vec3:
    """`value` as a Vec3; ValueError naming `name` unless it has exactly 3 components."""
    if len(value) != 3:
        raise ValueError(f"{name} must have 3 components (joints 5, 6, 7), got {len(value)}")
    return (float(value[0]), float(value[1]), float(value[2]))
