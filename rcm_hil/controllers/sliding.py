"""Pieces shared by the sliding-mode controllers: surface, reference state, model torque.

Paper eqs. 3–5: e = q − q_d, s = ė + λe, q̇_r = q̇_d − λe, q̈_r = q̈_d − λė.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from rcm_hil.controllers.base import Measurement, Setpoint
from rcm_hil.model.linalg import Vec3, add, matvec
from rcm_hil.model.nominal import NominalModel

Switching = Literal["sgn", "sat"]
GravityAt = Literal["measured", "desired"]


@dataclass(frozen=True, slots=True)
class SlidingTerms:
    """e (rad, m), ė, s (rad/s, m/s), q̇_r (rad/s, m/s), q̈_r (rad/s², m/s²)."""

    e: Vec3
    de: Vec3
    s: Vec3
    dq_r: Vec3
    ddq_r: Vec3


def sliding_terms(lam: Vec3, ref: Setpoint, meas: Measurement) -> SlidingTerms:
    """Eqs. 3–5 for slope λ (1/s)."""
    e = tuple(meas.q[i] - ref.q[i] for i in range(3))
    de = tuple(meas.dq[i] - ref.dq[i] for i in range(3))
    return SlidingTerms(
        e=e,  # type: ignore[arg-type]
        de=de,  # type: ignore[arg-type]
        s=tuple(de[i] + lam[i] * e[i] for i in range(3)),  # type: ignore[arg-type]
        dq_r=tuple(ref.dq[i] - lam[i] * e[i] for i in range(3)),  # type: ignore[arg-type]
        ddq_r=tuple(ref.ddq[i] - lam[i] * de[i] for i in range(3)),  # type: ignore[arg-type]
    )


def model_torque(
    model: NominalModel,
    meas: Measurement,
    ref: Setpoint,
    terms: SlidingTerms,
    gravity_at: GravityAt,
) -> Vec3:
    """M̂(q) q̈_r + (Ĉ(q, q̇) + B̂) q̇_r + Ĝ: the model part of eqs. 6 and 12 (N·m, N·m, N).

    B̂ is the viscous friction the model knows (zero by default). Eq. 6 evaluates Ĝ at the
    measured q, eq. 12 at q_d; `gravity_at` selects which.
    """
    q_gravity = ref.q if gravity_at == "desired" else None
    m, c, g = model.dynamics(meas.q, meas.dq, q_gravity)
    b = model.viscous()
    damping = (b[0] * terms.dq_r[0], b[1] * terms.dq_r[1], b[2] * terms.dq_r[2])
    return add(add(matvec(m, terms.ddq_r), matvec(c, terms.dq_r)), add(damping, g))


def switch(s: float, boundary_layer: float, kind: Switching) -> float:
    """sgn(s) (sgn(0) = 0), or the saturation of eq. 9 with thickness Δ = boundary_layer."""
    if kind == "sat" and boundary_layer > 0.0:
        return max(-1.0, min(1.0, s / boundary_layer))
    return (s > 0.0) - (s < 0.0)
