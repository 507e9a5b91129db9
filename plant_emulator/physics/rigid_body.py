"""Closed-form rigid-body dynamics of the three-joint RCM (docs/rcm_model.md, paper Table I).

All three joint axes meet at the origin of frame 1, (0, 0, d5) in the base frame: that point is
the remote centre. Frame 2 rotates about it with angular velocity, in frame-2 coordinates,

    ω₂ = (−sin q6 · q̇5,  q̇6,  cos q6 · q̇5),

and link 3 translates along z₂ by q7. Writing each link's kinetic energy in frame 2 (frame 1 for
link 1) gives H(q) in closed form: it does not depend on q5, and depends on q6 and q7 only
through the terms below. The Coriolis matrix uses the Christoffel symbols of the analytic
∂H/∂q6 and ∂H/∂q7, so Ḣ − 2C is skew-symmetric by construction.

Notation (link k = 1, 2, 3): centre of mass c_k = (x_k, y_k, z_k) in frame k, principal moments
(Ax_k, Ay_k, Az_k), mass m_k; Z = z₃ + q7 is the height of link 3's centre of mass in frame 2, and
for k = 2, 3: u_k = cos q6·x_k + sin q6·ẑ_k, w_k = −sin q6·x_k + cos q6·ẑ_k with ẑ₂ = z₂, ẑ₃ = Z.

Joint-side units: N·m for joints 5, 6, N for joint 7; q in rad, rad, m. Plain floats: this runs
at the sub-step rate (≥ 10 kHz), where a numpy call costs more than the whole expression.
"""

import math
from dataclasses import dataclass
from typing import Protocol

from plant_emulator.params import LinkParams, Vec3

Mat3 = tuple[Vec3, Vec3, Vec3]


class RigidBodyParams(Protocol):
    """The part of PlantParams the rigid-body model reads."""

    @property
    def links(self) -> tuple[LinkParams, LinkParams, LinkParams]: ...

    @property
    def d5(self) -> float: ...

    @property
    def gravity(self) -> Vec3: ...


@dataclass(frozen=True, slots=True)
class RigidBodyConstants:
    """The link-parameter products the closed forms use, computed once per parameter set.

    Notation of the module docstring (`_sq` a square, `neg_` a negation); units kg, m, kg·m²,
    m/s² and their products. Each constant is a leading sub-expression of the formula it
    enters, evaluated in the same order, so the closed forms give the same floats as when
    written out from the link data.
    """

    m2: float
    m3: float
    x2: float
    z2: float
    x3: float
    z3: float
    y2_sq: float
    y3_sq: float
    x3_sq: float
    h00_link1: float
    """m1·(x1² + z1²) + Ay1, kg·m²."""
    h11_link2: float
    """m2·(x2² + z2²) + Ay2, kg·m²."""
    ay3: float
    m2y2: float
    m3y3: float
    neg_m3: float
    neg_m3y3: float
    two_m3: float
    h12: float
    """−m3·x3, kg·m."""
    ax: float
    """Ax2 + Ax3, kg·m²."""
    az: float
    """Az2 + Az3, kg·m²."""
    ax_minus_az: float
    gx: float
    gy: float
    gz: float
    moment1_x: float
    """m1·x1, kg·m (first mass moment of link 1 along x1)."""
    moment_b: float
    """m1·z1 + m2·y2 + m3·y3, kg·m."""


def rigid_body_constants(p: RigidBodyParams) -> RigidBodyConstants:
    """The constants of the closed forms for one parameter set."""
    link1, link2, link3 = p.links
    m1, m2, m3 = link1.mass, link2.mass, link3.mass
    x1, _, z1 = link1.com
    x2, y2, z2 = link2.com
    x3, y3, z3 = link3.com
    ax = link2.inertia[0] + link3.inertia[0]
    az = link2.inertia[2] + link3.inertia[2]
    gx, gy, gz = p.gravity
    return RigidBodyConstants(
        m2=m2,
        m3=m3,
        x2=x2,
        z2=z2,
        x3=x3,
        z3=z3,
        y2_sq=y2 * y2,
        y3_sq=y3 * y3,
        x3_sq=x3 * x3,
        h00_link1=m1 * (x1 * x1 + z1 * z1) + link1.inertia[1],
        h11_link2=m2 * (x2 * x2 + z2 * z2) + link2.inertia[1],
        ay3=link3.inertia[1],
        m2y2=m2 * y2,
        m3y3=m3 * y3,
        neg_m3=-m3,
        neg_m3y3=-m3 * y3,
        two_m3=2.0 * m3,
        h12=-m3 * x3,
        ax=ax,
        az=az,
        ax_minus_az=ax - az,
        gx=gx,
        gy=gy,
        gz=gz,
        moment1_x=m1 * x1,
        moment_b=m1 * z1 + m2 * y2 + m3 * y3,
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
    """H(q) and the bias C(q, q̇)·q̇ + G(q) in one pass, for the integrator.

    Units as inertia_matrix and gravity_vector.
    """
    h00, h01, h02, h11, h12, h22, b5, b6, b7 = dynamics_terms_flat(
        rigid_body_constants(p), q[0], q[1], q[2], dq[0], dq[1], dq[2]
    )
    return ((h00, h01, h02), (h01, h11, h12), (h02, h12, h22)), (b5, b6, b7)


def dynamics_terms_flat(
    k: RigidBodyConstants, q5: float, q6: float, q7: float, v5: float, v6: float, v7: float
) -> tuple[float, ...]:
    """dynamics_terms on scalars, for the integrator's sub-step loop.

    Returns (H00, H01, H02, H11, H12, H22, bias5, bias6, bias7). It repeats the expressions of
    _inertia_and_partials and gravity_vector written out, because building the matrices, the
    partials and calling both costs more than the arithmetic at ≥ 10 kHz. C·q̇ is written as
    Ḣ·q̇ − ½ (q̇ᵀ ∂_k H q̇)_k, which avoids building C.
    """
    m2, m3, x2, z2, x3 = k.m2, k.m3, k.x2, k.z2, k.x3
    s1 = math.sin(q6)
    c1 = math.cos(q6)
    big_z = k.z3 + q7
    u2 = c1 * x2 + s1 * z2
    w2 = -s1 * x2 + c1 * z2
    u3 = c1 * x3 + s1 * big_z
    w3 = -s1 * x3 + c1 * big_z
    h00 = (
        k.h00_link1
        + m2 * (k.y2_sq + u2 * u2)
        + m3 * (k.y3_sq + u3 * u3)
        + k.ax * s1 * s1
        + k.az * c1 * c1
    )
    h01 = -(k.m2y2 * w2 + k.m3y3 * w3)
    h02 = k.neg_m3y3 * s1
    h11 = k.h11_link2 + m3 * (k.x3_sq + big_z * big_z) + k.ay3

    # Non-zero entries of ∂H/∂q6 (d..) and ∂H/∂q7 (e..), as in _inertia_and_partials.
    d00 = 2.0 * (m2 * u2 * w2 + m3 * u3 * w3 + k.ax_minus_az * s1 * c1)
    d01 = k.m2y2 * u2 + k.m3y3 * u3
    d02 = k.neg_m3y3 * c1
    e00 = k.two_m3 * u3 * s1
    e11 = k.two_m3 * big_z
    d6v0 = d00 * v5 + d01 * v6 + d02 * v7
    d6v1 = d01 * v5
    d6v2 = d02 * v5
    d7v0 = e00 * v5 + d02 * v6
    d7v1 = d02 * v5 + e11 * v6

    s0 = math.sin(q5)
    c0 = math.cos(q5)
    a_distal = m2 * u2 + m3 * u3
    a = k.moment1_x + a_distal
    b = k.moment_b
    w = m2 * w2 + m3 * w3
    gx, gy, gz = k.gx, k.gy, k.gz
    horizontal = gx * c0 + gy * s0
    return (
        h00,
        h01,
        h02,
        h11,
        k.h12,
        m3,
        v6 * d6v0 + v7 * d7v0 + (gx * (s0 * a + c0 * b) - gy * (c0 * a - s0 * b)),
        v6 * d6v1
        + v7 * d7v1
        - 0.5 * (v5 * d6v0 + v6 * d6v1 + v7 * d6v2)
        + (-w * horizontal + gz * a_distal),
        v6 * d6v2 - 0.5 * (v5 * d7v0 + v6 * d7v1) + k.neg_m3 * (s1 * horizontal + gz * c1),
    )
