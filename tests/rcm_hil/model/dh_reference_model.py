"""Test oracle: the RCM dynamics through a generic standard-DH chain (paper Table I).

This is how the controller's model was first written: link Jacobians from the frames, H from
the Jacobians, C from the Christoffel symbols of numerically assembled ∂H/∂q, G from the
Jacobians. It is slow (≈ 80 µs per M, C, G) but general, so it checks the closed form in
`rcm_hil.model.nominal` independently of that derivation. Joint order 5, 6, 7 = index 0, 1, 2;
frame i is the frame after A_1 … A_i; link i (0-based) is attached to frame i + 1.
"""

from __future__ import annotations

import math

from rcm_hil.joint_values import Vec3
from rcm_hil.model import ModelParams
from rcm_hil.model.linalg import ZERO3, Mat3

REVOLUTE = (True, True, False)
_IDENTITY: Mat3 = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
_ALPHA = (-math.pi / 2.0, math.pi / 2.0, 0.0)


def add(a: Vec3, b: Vec3) -> Vec3:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a: Vec3, b: Vec3) -> Vec3:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def dot(a: Vec3, b: Vec3) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a: Vec3, b: Vec3) -> Vec3:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def matvec(m: Mat3, v: Vec3) -> Vec3:
    return (dot(m[0], v), dot(m[1], v), dot(m[2], v))


def transpose(m: Mat3) -> Mat3:
    return (
        (m[0][0], m[1][0], m[2][0]),
        (m[0][1], m[1][1], m[2][1]),
        (m[0][2], m[1][2], m[2][2]),
    )


def matmul(a: Mat3, b: Mat3) -> Mat3:
    bt = transpose(b)
    return (
        (dot(a[0], bt[0]), dot(a[0], bt[1]), dot(a[0], bt[2])),
        (dot(a[1], bt[0]), dot(a[1], bt[1]), dot(a[1], bt[2])),
        (dot(a[2], bt[0]), dot(a[2], bt[1]), dot(a[2], bt[2])),
    )


class Frames:
    """Rotation R_i (base ← frame i) and origin o_i (m) of frames 0…3."""

    def __init__(self, q: Vec3, d5: float) -> None:
        rotations, origins = [_IDENTITY], [ZERO3]
        for theta, d, alpha in (
            (q[0], d5, _ALPHA[0]),
            (q[1], 0.0, _ALPHA[1]),
            (0.0, q[2], _ALPHA[2]),
        ):
            # Rz(θ)·Tz(d)·Rx(α); a = 0 on every RCM link
            ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
            rot = ((ct, -st * ca, st * sa), (st, ct * ca, -ct * sa), (0.0, sa, ca))
            origins.append(add(origins[-1], matvec(rotations[-1], (0.0, 0.0, d))))
            rotations.append(matmul(rotations[-1], rot))
        self.rotation, self.origin = rotations, origins

    def axis(self, i: int) -> Vec3:
        """z axis of frame i in the base frame (joint i+1's axis)."""
        r = self.rotation[i]
        return (r[0][2], r[1][2], r[2][2])

    def point_derivative(self, joint: int, point: Vec3) -> Vec3:
        """∂p/∂q_joint of a point p rigidly attached after `joint`."""
        if REVOLUTE[joint]:
            return cross(self.axis(joint), sub(point, self.origin[joint]))
        return self.axis(joint)

    def direction_derivative(self, joint: int, direction: Vec3) -> Vec3:
        """∂v/∂q_joint of a direction v rigidly attached after `joint` (prismatic: 0)."""
        return cross(self.axis(joint), direction) if REVOLUTE[joint] else ZERO3

    def centre_of_mass(self, link: int, com: Vec3) -> Vec3:
        """Base-frame position (m) of a point given in link `link`'s frame."""
        return add(self.origin[link + 1], matvec(self.rotation[link + 1], com))


def _weighted(inertia: Vec3, a: Vec3, b: Vec3) -> float:
    return inertia[0] * a[0] * b[0] + inertia[1] * a[1] * b[1] + inertia[2] * a[2] * b[2]


def _link_jacobians(f: Frames, i: int, com: Vec3):
    """Link i's COM Jacobian columns jv, body-frame angular columns wb, and ∂/∂q_n of both."""
    rot_t = transpose(f.rotation[i + 1])
    p = f.centre_of_mass(i, com)
    jv, wb, djv, dwb = [], [], [], []
    for j in range(i + 1):
        if REVOLUTE[j]:
            jv.append(cross(f.axis(j), sub(p, f.origin[j])))
            wb.append(matvec(rot_t, f.axis(j)))
        else:
            jv.append(f.axis(j))
            wb.append(ZERO3)
    for n in range(i + 1):
        # joint n moves the link always, and axis j iff n < j
        dp = f.point_derivative(n, p)
        djv_n, dwb_n = [], []
        for j in range(i + 1):
            z = f.axis(j)
            dz = f.direction_derivative(n, z) if n < j else ZERO3
            if REVOLUTE[j]:
                do = f.point_derivative(n, f.origin[j]) if n < j else ZERO3
                djv_n.append(add(cross(dz, sub(p, f.origin[j])), cross(z, sub(dp, do))))
                # ∂(Rᵀz_j)/∂q_n = −Rᵀ(z_n × z_j) for j ≤ n ≤ i
                if REVOLUTE[n] and j <= n:
                    w = matvec(rot_t, cross(f.axis(n), z))
                    dwb_n.append((-w[0], -w[1], -w[2]))
                else:
                    dwb_n.append(ZERO3)
            else:
                djv_n.append(dz)
                dwb_n.append(ZERO3)
        djv.append(djv_n)
        dwb.append(dwb_n)
    return jv, wb, djv, dwb


class DhReferenceModel:
    """M̂, Ĉ, Ĝ of the same `ModelParams` as `NominalModel`, through the generic DH chain."""

    def __init__(self, params: ModelParams) -> None:
        self.params = params
        self._links = [(link.mass, tuple(link.com), tuple(link.inertia)) for link in params.links]

    def _terms(self, q: Vec3):
        f = Frames(q, self.params.d5)
        return [
            (m, inertia, *_link_jacobians(f, i, com))
            for i, (m, com, inertia) in enumerate(self._links)
        ]

    def M(self, q: Vec3, terms=None) -> Mat3:
        h = [[0.0] * 3 for _ in range(3)]
        for m, inertia, jv, wb, _, _ in terms or self._terms(q):
            for k in range(len(jv)):
                for col in range(len(jv)):
                    h[k][col] += m * dot(jv[k], jv[col]) + _weighted(inertia, wb[k], wb[col])
        for k in range(3):
            h[k][k] += self.params.reflected_inertia[k]
        return tuple(tuple(row) for row in h)  # type: ignore[return-value]

    def C(self, q: Vec3, dq: Vec3, terms=None) -> Mat3:
        dh = [[[0.0] * 3 for _ in range(3)] for _ in range(3)]  # dh[n][k][l] = ∂H_kl/∂q_n
        for m, inertia, jv, wb, djv, dwb in terms or self._terms(q):
            for n in range(len(djv)):
                for k in range(len(jv)):
                    for col in range(len(jv)):
                        dh[n][k][col] += (
                            m * (dot(djv[n][k], jv[col]) + dot(jv[k], djv[n][col]))
                            + _weighted(inertia, dwb[n][k], wb[col])
                            + _weighted(inertia, wb[k], dwb[n][col])
                        )
        # C_kj = Σ_n ½ (∂H_kj/∂q_n + ∂H_kn/∂q_j − ∂H_jn/∂q_k) q̇_n
        return tuple(  # type: ignore[return-value]
            tuple(
                0.5 * sum((dh[n][k][j] + dh[j][k][n] - dh[k][j][n]) * dq[n] for n in range(3))
                for j in range(3)
            )
            for k in range(3)
        )

    def G(self, q: Vec3, terms=None) -> Vec3:
        # U = −Σ m_i g0·p_ci  ⇒  G_k = −Σ m_i g0·J_v,i[:, k]
        g = tuple(self.params.gravity)
        terms = terms or self._terms(q)
        return tuple(  # type: ignore[return-value]
            -sum(m * dot(g, jv[k]) for m, _, jv, _, _, _ in terms if k < len(jv)) for k in range(3)
        )

    def potential(self, q: Vec3) -> float:
        """U(q) = −Σ m_i g0·p_ci (J), for checking Ĝ = ∂U/∂q."""
        f = Frames(q, self.params.d5)
        g = tuple(self.params.gravity)
        return -sum(
            m * dot(g, f.centre_of_mass(i, com)) for i, (m, com, _) in enumerate(self._links)
        )

    def viscous(self) -> Vec3:
        return tuple(self.params.viscous)  # type: ignore[return-value]

    def dynamics(self, q: Vec3, dq: Vec3, q_gravity: Vec3 | None = None):
        """(M, C, G) sharing one kinematics pass, as the first controller model did."""
        terms = self._terms(q)
        return (
            self.M(q, terms),
            self.C(q, dq, terms),
            self.G(q, terms) if q_gravity is None else self.G(q_gravity),
        )

    def reference_torque(
        self, q: Vec3, dq: Vec3, dq_r: Vec3, ddq_r: Vec3, q_gravity: Vec3 | None = None
    ) -> Vec3:
        """M q̈_r + (C + B) q̇_r + G(q_gravity or q), assembled from the matrices."""
        m, c, g = self.dynamics(q, dq, q_gravity)
        damping = tuple(b * v for b, v in zip(self.params.viscous, dq_r, strict=True))
        return add(add(matvec(m, ddq_r), matvec(c, dq_r)), add(damping, g))  # type: ignore[arg-type]
