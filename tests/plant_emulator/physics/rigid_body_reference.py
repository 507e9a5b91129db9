"""The closed forms H(q), C(q, q̇) and G(q) of the rigid body, one function each (test code only:
the plant's integrator writes the same expressions out in
plant_emulator.physics.rigid_body.dynamics_terms_flat, which is checked against these, and these
against the independent DH chain of dh_reference).

Notation of plant_emulator.physics.rigid_body's docstring. Joint-side units: N·m for joints 5, 6,
N for joint 7; q in rad, rad, m.
"""

import math

from plant_emulator.params import Vec3
from plant_emulator.physics.rigid_body import (
    Mat3,
    RigidBodyConstants,
    RigidBodyParams,
    dynamics_terms_flat,
    rigid_body_constants,
)


def _inertia_and_partials(q: Vec3, k: RigidBodyConstants) -> tuple[Mat3, Mat3, Mat3]:
    """H(q) and its partial derivatives ∂H/∂q6, ∂H/∂q7 (∂H/∂q5 = 0)."""
    m2, m3 = k.m2, k.m3
    s = math.sin(q[1])
    c = math.cos(q[1])
    big_z = k.z3 + q[2]
    u2 = c * k.x2 + s * k.z2
    w2 = -s * k.x2 + c * k.z2
    u3 = c * k.x3 + s * big_z
    w3 = -s * k.x3 + c * big_z

    h00 = (
        k.h00_link1
        + m2 * (k.y2_sq + u2 * u2)
        + m3 * (k.y3_sq + u3 * u3)
        + k.ax * s * s
        + k.az * c * c
    )
    h01 = -(k.m2y2 * w2 + k.m3y3 * w3)
    h02 = k.neg_m3y3 * s
    h11 = k.h11_link2 + m3 * (k.x3_sq + big_z * big_z) + k.ay3
    inertia = ((h00, h01, h02), (h01, h11, k.h12), (h02, k.h12, m3))

    # ∂/∂q6: ∂u/∂q6 = w, ∂w/∂q6 = −u.
    d00 = 2.0 * (m2 * u2 * w2 + m3 * u3 * w3 + k.ax_minus_az * s * c)
    d01 = k.m2y2 * u2 + k.m3y3 * u3
    d02 = k.neg_m3y3 * c
    d_q6 = ((d00, d01, d02), (d01, 0.0, 0.0), (d02, 0.0, 0.0))

    # ∂/∂q7: ∂u3/∂q7 = sin q6, ∂w3/∂q7 = cos q6; ∂H01/∂q7 = −m3·y3·cos q6 = ∂H02/∂q6.
    e00 = k.two_m3 * u3 * s
    e11 = k.two_m3 * big_z
    d_q7 = ((e00, d02, 0.0), (d02, e11, 0.0), (0.0, 0.0, 0.0))
    return inertia, d_q6, d_q7


def inertia_matrix(q: Vec3, p: RigidBodyParams) -> Mat3:
    """H(q) without motor inertia; kg·m² / kg·m / kg blocks for the rotary/prismatic joints."""
    return _inertia_and_partials(q, rigid_body_constants(p))[0]


def _matvec(a: Mat3, v: Vec3) -> Vec3:
    return (
        a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2],
        a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
        a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2],
    )


def coriolis_matrix(q: Vec3, dq: Vec3, p: RigidBodyParams) -> Mat3:
    """C(q, q̇) from the Christoffel symbols of H: C_kj = ½(Ḣ_kj + (∂_j H q̇)_k − (∂_k H q̇)_j).

    Units: N·m·s/rad (rotary rows), N·s/m (prismatic row); C(q, q̇)·q̇ is the Coriolis and
    centrifugal torque.
    """
    _, d_q6, d_q7 = _inertia_and_partials(q, rigid_body_constants(p))
    partials_times_dq = ((0.0, 0.0, 0.0), _matvec(d_q6, dq), _matvec(d_q7, dq))
    h_dot = tuple(
        tuple(dq[1] * d_q6[k][j] + dq[2] * d_q7[k][j] for j in range(3)) for k in range(3)
    )
    return tuple(  # type: ignore[return-value]
        tuple(
            0.5 * (h_dot[k][j] + partials_times_dq[j][k] - partials_times_dq[k][j])
            for j in range(3)
        )
        for k in range(3)
    )


def gravity_vector(q: Vec3, p: RigidBodyParams) -> Vec3:
    """G(q) = ∂U/∂q with U = −Σ m_k g₀·p_ck; N·m, N·m, N."""
    k = rigid_body_constants(p)
    s0, c0 = math.sin(q[0]), math.cos(q[0])
    s1, c1 = math.sin(q[1]), math.cos(q[1])
    big_z = k.z3 + q[2]
    # First mass moment Σ m_k p_ck about the remote centre = (c0·A − s0·B, s0·A + c0·B, const + W).
    a_distal = k.m2 * (c1 * k.x2 + s1 * k.z2) + k.m3 * (c1 * k.x3 + s1 * big_z)
    a = k.moment1_x + a_distal
    b = k.moment_b
    w = k.m2 * (-s1 * k.x2 + c1 * k.z2) + k.m3 * (-s1 * k.x3 + c1 * big_z)
    horizontal = k.gx * c0 + k.gy * s0
    return (
        k.gx * (s0 * a + c0 * b) - k.gy * (c0 * a - s0 * b),
        -w * horizontal + k.gz * a_distal,
        k.neg_m3 * (s1 * horizontal + k.gz * c1),
    )


def dynamics_terms(q: Vec3, dq: Vec3, p: RigidBodyParams) -> tuple[Mat3, Vec3]:
    """H(q) and the bias C(q, q̇)·q̇ + G(q) of the integrator's dynamics_terms_flat, as matrices.

    Units as inertia_matrix and gravity_vector.
    """
    h00, h01, h02, h11, h12, h22, b5, b6, b7 = dynamics_terms_flat(
        rigid_body_constants(p), q[0], q[1], q[2], dq[0], dq[1], dq[2]
    )
    return ((h00, h01, h02), (h01, h11, h12), (h02, h12, h22)), (b5, b6, b7)
