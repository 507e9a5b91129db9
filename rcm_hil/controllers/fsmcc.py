"""Adaptive fuzzy sliding-mode controller with friction compensation (FSMCC), eqs. 10–12.

τ = M̂ q̈_r + Ĉ q̇_r + Ĝ(q_d) − A s − W sgn(s) + F̂(q̇ | θ),  F̂_i = θ_iᵀ ξ(q̇_i)  (i = 5, 6)
θ̇_i = −(1/Γ_i) s_i ξ(q̇_i)                                            (eq. 11)

Sign derivation (the paper prints τ = τ̂ − F̂; its plant eq. 2 puts the friction on the left,
M q̈ + C q̇ + G + F = τ, so a compensation must *add* the friction estimate):
with s = q̇ − q̇_r and C q̇ = C s + C q̇_r, the plant gives
    M ṡ = τ − (M q̈_r + C q̇_r + G) − C s − F.
With an exact model and the law above,
    M ṡ = −(C + A) s − W sgn(s) + F̂ − F.
Write the friction as F = θ*ᵀ ξ + ε (ε the best approximation error) and θ̃ = θ* − θ, so
F̂ − F = −θ̃ᵀ ξ − ε. The paper's Lyapunov function V = ½ sᵀ M s + ½ Σ θ̃_iᵀ Γ_i θ̃_i has,
using the skew symmetry of Ṁ − 2C and θ̃̇ = −θ̇,
    V̇ = −sᵀ A s − Σ_i s_i (ε_i + W_i sgn s_i) − Σ_i θ̃_iᵀ (s_i ξ_i + Γ_i θ̇_i).
Eq. 11 as printed, θ̇_i = −s_i ξ_i / Γ_i, cancels the last sum, and W_i ≥ |ε_i| leaves
V̇ ≤ −sᵀ A s ≤ 0. Both printed signs are thus consistent only with +F̂ in τ; with −F̂ the
adaptive law would need the opposite sign. Intuition: s > 0 means the joint runs ahead of its
reference, so the forward push F̂ must shrink, which θ̇ ∝ −s does.

θ is kept in the box |θ_l| ≤ theta_bound by clamping after each Euler step; that is the
projection onto the box, which leaves V̇ unchanged or smaller whenever θ* lies inside the box.
The model mismatch ΔM q̈_r + ΔC q̇_r + ΔG enters ε and must be covered by W as well.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

from bench_common.config_fields import field_doc
from rcm_hil.controllers.base import Internals
from rcm_hil.controllers.fuzzy import fuzzy_basis
from rcm_hil.controllers.sliding import GravityAt, Switching, sliding_terms, switch
from rcm_hil.joint_values import Measurement, Setpoint, Vec3
from rcm_hil.model.linalg import as_vec3
from rcm_hil.model.nominal import NominalModel

COMPENSATED_JOINTS = (0, 1)
"""Joints whose friction the fuzzy system estimates: 5 and 6 (paper §III.B)."""

_PAPER_CENTRES = (-math.pi / 6.0, -math.pi / 12.0, 0.0, math.pi / 12.0, math.pi / 6.0)


@dataclass(frozen=True, slots=True)
class FsmccParams:
    """Gains of the FSMCC; defaults are Table II and §III.B."""

    TYPE: ClassVar[str] = "fsmcc"

    lam: tuple[float, ...] = field(
        default=(10.0, 10.0, 10.0),
        metadata=field_doc("λ, slope of the sliding surface s = ė + λe, 1/s", 0.0),
    )
    a: tuple[float, ...] = field(
        default=(20.0, 20.0, 20.0),
        metadata=field_doc("A (Table II's Λ), gain on s: N·m·s/rad (5, 6), N·s/m (7)", 0.0),
    )
    w: tuple[float, ...] = field(
        default=(1.5, 1.5, 1.5),
        metadata=field_doc("W, robust gain: N·m (5, 6), N (7)", 0.0),
    )
    gamma: float = field(
        default=1e-4,
        metadata=field_doc("Γ of eq. 11, θ̇ = −s·ξ/Γ (Table II): rad/(N·m)", 1e-12),
    )
    robust: Switching = field(
        default="sgn", metadata=field_doc("robust term W·sgn(s) (eq. 12) or W·sat(s/Δ_W)")
    )
    robust_boundary_layer: tuple[float, ...] = field(
        default=(0.1, 0.1, 0.1),
        metadata=field_doc("Δ_W of the saturated robust term: rad/s (5, 6), m/s (7)", 0.0),
    )
    centres: tuple[float, ...] = field(
        default=_PAPER_CENTRES,
        metadata=field_doc("membership centres NB, NS, ZO, PS, PB on q̇, rad/s"),
    )
    width: float = field(
        default=math.pi / 2.0,
        metadata=field_doc("Gaussian membership width σ, rad/s", 1e-9),
    )
    theta_initial: tuple[float, ...] = field(
        default=(0.0, 0.0, 0.0, 0.0, 0.0),
        metadata=field_doc("initial consequents θ (one per centre, both joints), N·m"),
    )
    theta_bound: float = field(
        default=30.0,
        metadata=field_doc("projection bound |θ_l| ≤ theta_bound, N·m", 0.0),
    )
    gravity_at: GravityAt = field(
        default="desired", metadata=field_doc("evaluate Ĝ at q_d (eq. 12) or at the measured q")
    )

    def __post_init__(self) -> None:
        for name in ("lam", "a", "w", "robust_boundary_layer"):
            as_vec3(name, getattr(self, name))
        if len(self.theta_initial) != len(self.centres) or not self.centres:
            raise ValueError("theta_initial needs one value per membership centre")


@dataclass(frozen=True, slots=True)
class FsmccState:
    """Adaptive consequents θ_i (N·m) of joints 5 and 6."""

    theta: tuple[tuple[float, ...], ...]


class FuzzySlidingModeController:
    """Eqs. 10–12 with the signs derived in this module's docstring."""

    Params = FsmccParams  # what the registry reads from the entry point
    __slots__ = (
        "_a",
        "_bound",
        "_centres",
        "_delta",
        "_gamma",
        "_gravity_at_setpoint",
        "_lam",
        "_w",
        "_width",
        "model",
        "params",
    )

    def __init__(self, params: FsmccParams, model: NominalModel) -> None:
        self.params = params
        self.model = model
        self._lam = as_vec3("lam", params.lam)
        self._a = as_vec3("a", params.a)
        self._w = as_vec3("w", params.w)
        self._delta = as_vec3("robust_boundary_layer", params.robust_boundary_layer)
        self._gravity_at_setpoint = params.gravity_at == "desired"
        self._centres = tuple(float(c) for c in params.centres)
        self._width = float(params.width)
        self._gamma = float(params.gamma)
        self._bound = float(params.theta_bound)

    def initial_state(self) -> FsmccState:
        """θ = theta_initial on both compensated joints."""
        theta0 = tuple(float(v) for v in self.params.theta_initial)
        return FsmccState(theta=tuple(theta0 for _ in COMPENSATED_JOINTS))

    def update(
        self, t: float, state: FsmccState, ref: Setpoint, meas: Measurement, dt: float
    ) -> tuple[Vec3, FsmccState, Internals]:
        """Joint torque (N·m, N·m, N) from eq. 12 with θ, then one Euler step of eq. 11."""
        e, s, dq_r, ddq_r = sliding_terms(self._lam, ref, meas)
        t5, t6, t7 = self.model.reference_torque(
            meas.q, meas.dq, dq_r, ddq_r, ref.q if self._gravity_at_setpoint else None
        )
        # COMPENSATED_JOINTS = (0, 1), unrolled: this runs every control period
        theta5, theta6 = state.theta
        f5, next5 = self._adapt(theta5, meas.dq[0], s[0], dt)
        f6, next6 = self._adapt(theta6, meas.dq[1], s[1], dt)
        s5, s6, s7 = s
        a5, a6, a7 = self._a
        w5, w6, w7 = self._w
        bl5, bl6, bl7 = self._delta
        kind = self.params.robust
        tau = (
            t5 - a5 * s5 - w5 * switch(s5, bl5, kind) + f5,
            t6 - a6 * s6 - w6 * switch(s6, bl6, kind) + f6,
            t7 - a7 * s7 - w7 * switch(s7, bl7, kind),
        )
        internals = Internals(e=e, s=s, f_hat=(f5, f6, 0.0), theta=state.theta)
        return tau, FsmccState(theta=(next5, next6)), internals

    def _adapt(
        self, theta: tuple[float, ...], dq: float, s: float, dt: float
    ) -> tuple[float, tuple[float, ...]]:
        """F̂ = θᵀξ(q̇) (N·m) of one joint and θ after one Euler step of eq. 11, clamped.

        q̇: the joint's measured velocity (rad/s); s: its sliding variable (rad/s); dt in s.
        """
        xi = fuzzy_basis(dq, self._centres, self._width)
        step = dt / self._gamma * s
        bound = self._bound
        f_hat = 0.0
        theta_next = []
        for th, x in zip(theta, xi, strict=True):
            f_hat += th * x
            # max(−bound, min(bound, v)) spelt out: the same values (NaN included), no calls
            v = th - step * x
            v = v if v < bound else bound
            theta_next.append(v if v > -bound else -bound)
        return f_hat, tuple(theta_next)
