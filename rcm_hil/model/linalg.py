"""Small 3-vector and 3×3-matrix algebra on plain float tuples.

The controller's hot path works on three joints; at this size tuple arithmetic is faster in
CPython than numpy's per-call overhead (measured in ``benchmarks/control.py``).
"""

from __future__ import annotations

Vec3 = tuple[float, float, float]
Mat3 = tuple[Vec3, Vec3, Vec3]

ZERO3: Vec3 = (0.0, 0.0, 0.0)


def add(a: Vec3, b: Vec3) -> Vec3:
    """a + b."""
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a: Vec3, b: Vec3) -> Vec3:
    """a − b."""
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def scale(k: float, a: Vec3) -> Vec3:
    """k · a."""
    return (k * a[0], k * a[1], k * a[2])


def dot(a: Vec3, b: Vec3) -> float:
    """aᵀ b."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a: Vec3, b: Vec3) -> Vec3:
    """a × b."""
    return (
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    )


def matvec(m: Mat3, v: Vec3) -> Vec3:
    """m · v."""
    return (dot(m[0], v), dot(m[1], v), dot(m[2], v))


def transpose(m: Mat3) -> Mat3:
    """mᵀ."""
    return (
        (m[0][0], m[1][0], m[2][0]),
        (m[0][1], m[1][1], m[2][1]),
        (m[0][2], m[1][2], m[2][2]),
    )


def matmul(a: Mat3, b: Mat3) -> Mat3:
    """a · b."""
    bt = transpose(b)
    return (
        (dot(a[0], bt[0]), dot(a[0], bt[1]), dot(a[0], bt[2])),
        (dot(a[1], bt[0]), dot(a[1], bt[1]), dot(a[1], bt[2])),
        (dot(a[2], bt[0]), dot(a[2], bt[1]), dot(a[2], bt[2])),
    )


def columns(m: Mat3) -> tuple[Vec3, Vec3, Vec3]:
    """The three columns of m."""
    return transpose(m)


def as_vec3(name: str, value: tuple[float, ...]) -> Vec3:
    """`value` as a Vec3; ValueError naming `name` unless it has exactly 3 components."""
    if len(value) != 3:
        raise ValueError(f"{name} must have 3 components (joints 5, 6, 7), got {len(value)}")
    return (float(value[0]), float(value[1]), float(value[2]))
