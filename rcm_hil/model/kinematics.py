"""Forward kinematics of the RCM chain (standard DH, paper Table I) and its Jacobians.

Joint order 5, 6, 7 = index 0, 1, 2: two revolute joints then one prismatic joint.
Frame i is the frame after A_1 … A_i; frame 0 is the base.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from rcm_hil.model.linalg import Mat3, Vec3, add, cross, matmul, matvec

REVOLUTE = (True, True, False)
"""Joint type per index: joints 5 and 6 revolute, joint 7 prismatic."""

_IDENTITY: Mat3 = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
_ALPHA = (-math.pi / 2.0, math.pi / 2.0, 0.0)


@dataclass(frozen=True, slots=True)
class Frames:
    """Rotation R_i (base ← frame i) and origin o_i (m) of frames 0…3."""

    rotation: tuple[Mat3, Mat3, Mat3, Mat3]
    origin: tuple[Vec3, Vec3, Vec3, Vec3]

    def axis(self, i: int) -> Vec3:
        """z axis of frame i in the base frame (joint i+1's axis)."""
        r = self.rotation[i]
        return (r[0][2], r[1][2], r[2][2])


def _dh(theta: float, d: float, alpha: float) -> tuple[Mat3, Vec3]:
    """Rz(θ)·Tz(d)·Rx(α) (a = 0 on every RCM link): rotation and translation (m)."""
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    rot: Mat3 = ((ct, -st * ca, st * sa), (st, ct * ca, -ct * sa), (0.0, sa, ca))
    return rot, (0.0, 0.0, d)


def frames(q: Vec3, d5: float) -> Frames:
    """Frames of the chain at joint position q (rad, rad, m); d5 in m."""
    links = (
        _dh(q[0], d5, _ALPHA[0]),
        _dh(q[1], 0.0, _ALPHA[1]),
        _dh(0.0, q[2], _ALPHA[2]),
    )
    rotations: list[Mat3] = [_IDENTITY]
    origins: list[Vec3] = [(0.0, 0.0, 0.0)]
    for rot, trans in links:
        origins.append(add(origins[-1], matvec(rotations[-1], trans)))
        rotations.append(matmul(rotations[-1], rot))
    return Frames(tuple(rotations), tuple(origins))  # type: ignore[arg-type]


def point_derivative(f: Frames, joint: int, point: Vec3) -> Vec3:
    """∂p/∂q_joint (m per joint unit) of a point p rigidly attached after `joint`."""
    z = f.axis(joint)
    if REVOLUTE[joint]:
        o = f.origin[joint]
        return cross(z, (point[0] - o[0], point[1] - o[1], point[2] - o[2]))
    return z


def direction_derivative(f: Frames, joint: int, direction: Vec3) -> Vec3:
    """∂v/∂q_joint of a direction v rigidly attached after `joint` (prismatic: 0)."""
    if REVOLUTE[joint]:
        return cross(f.axis(joint), direction)
    return (0.0, 0.0, 0.0)
