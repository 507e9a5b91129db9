"""Pieces shared by the sliding-mode controllers: surface, reference state, switching function.

Paper eqs. 3–5: e = q − q_d, s = ė + λe, q̇_r = q̇_d − λe, q̈_r = q̈_d − λė.
"""

from __future__ import annotations

from typing import Literal

from rcm_hil.joint_values import Measurement, Setpoint, Vec3

Switching = Literal["sgn", "sat"]
GravityAt = Literal["measured", "desired"]


def sliding_terms(lam: Vec3, ref: Setpoint, meas: Measurement) -> tuple[Vec3, Vec3, Vec3, Vec3]:
    """Eqs. 3–5 for slope λ (1/s): (e (rad, m), s (rad/s, m/s), q̇_r (rad/s, m/s),
    q̈_r (rad/s², m/s²)).

    A plain tuple rather than a value object: this runs every control period and the
    controllers unpack it at once.
    """
    q5, q6, q7 = meas.q
    d5, d6, d7 = meas.dq
    r5, r6, r7 = ref.q
    v5, v6, v7 = ref.dq
    a5, a6, a7 = ref.ddq
    l5, l6, l7 = lam
    e5, e6, e7 = q5 - r5, q6 - r6, q7 - r7
    de5, de6, de7 = d5 - v5, d6 - v6, d7 - v7
    return (
        (e5, e6, e7),
        (de5 + l5 * e5, de6 + l6 * e6, de7 + l7 * e7),
        (v5 - l5 * e5, v6 - l6 * e6, v7 - l7 * e7),
        (a5 - l5 * de5, a6 - l6 * de6, a7 - l7 * de7),
    )


def switch(s: float, boundary_layer: float, kind: Switching) -> float:
    """sgn(s) (sgn(0) = 0), or the saturation of eq. 9 with thickness Δ = boundary_layer."""
    if kind == "sat" and boundary_layer > 0.0:
        return max(-1.0, min(1.0, s / boundary_layer))
    return (s > 0.0) - (s < 0.0)
