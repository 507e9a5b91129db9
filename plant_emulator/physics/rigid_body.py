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


def dynamics_terms_flat(
    k: RigidBodyConstants, q5: float, q6: float, q7: float, v5: float, v6: float, v7: float
) -> tuple[float, ...]:
    """H(q) and the bias C(q, q̇)·q̇ + G(q) in one pass on scalars, for the integrator's sub-step
    loop.

    Returns (H00, H01, H02, H11, H12, H22, bias5, bias6, bias7): kg·m² / kg·m / kg blocks of H
    for the rotary/prismatic joints, bias in N·m, N·m, N. The expressions are written out,
    because building the matrices and the partials costs more than the arithmetic at ≥ 10 kHz;
    C·q̇ is written as Ḣ·q̇ − ½ (q̇ᵀ ∂_k H q̇)_k, which avoids building C. Checked against H, C
    and G as separate closed forms (tests/plant_emulator/physics/rigid_body_reference.py), which
    are checked against an independent DH chain.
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

    # Non-zero entries of ∂H/∂q6 (d..) and ∂H/∂q7 (e..); ∂H/∂q5 = 0.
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
