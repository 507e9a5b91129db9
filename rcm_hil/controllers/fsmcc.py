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

from rcm_hil.controllers.base import Internals, Measurement, Setpoint
from rcm_hil.controllers.fuzzy import fuzzy_basis
from rcm_hil.controllers.sliding import (
    GravityAt,
    Switching,
    model_torque,
    sliding_terms,
    switch,
)
from rcm_hil.model.linalg import Vec3, as_vec3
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
        metadata={"doc": "λ, slope of the sliding surface s = ė + λe, 1/s", "min": 0.0},
    )
    a: tuple[float, ...] = field(
        default=(20.0, 20.0, 20.0),
        metadata={"doc": "A (Table II's Λ), gain on s: N·m·s/rad (5, 6), N·s/m (7)", "min": 0.0},
    )
    w: tuple[float, ...] = field(
        default=(1.5, 1.5, 1.5),
        metadata={"doc": "W, robust gain: N·m (5, 6), N (7)", "min": 0.0},
    )
    gamma: float = field(
        default=1e-4,
        metadata={"doc": "Γ of eq. 11, θ̇ = −s·ξ/Γ (Table II): rad/(N·m)", "min": 1e-12},
    )
    robust: Switching = field(
        default="sgn", metadata={"doc": "robust term W·sgn(s) (eq. 12) or W·sat(s/Δ_W)"}
    )
    robust_boundary_layer: tuple[float, ...] = field(
        default=(0.1, 0.1, 0.1),
        metadata={"doc": "Δ_W of the saturated robust term: rad/s (5, 6), m/s (7)", "min": 0.0},
    )
    centres: tuple[float, ...] = field(
        default=_PAPER_CENTRES,
        metadata={"doc": "membership centres NB, NS, ZO, PS, PB on q̇, rad/s"},
    )
    width: float = field(
        default=math.pi / 2.0,
        metadata={"doc": "Gaussian membership width σ, rad/s", "min": 1e-9},
    )
    theta_initial: tuple[float, ...] = field(
        default=(0.0, 0.0, 0.0, 0.0, 0.0),
        metadata={"doc": "initial consequents θ (one per centre, both joints), N·m"},
    )
    theta_bound: float = field(
        default=30.0,
        metadata={"doc": "projection bound |θ_l| ≤ theta_bound, N·m", "min": 0.0},
    )
    gravity_at: GravityAt = field(
        default="desired", metadata={"doc": "evaluate Ĝ at q_d (eq. 12) or at the measured q"}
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

    __slots__ = ("_a", "_delta", "_lam", "_w", "model", "params")

    def __init__(self, params: FsmccParams, model: NominalModel) -> None:
        self.params = params
        self.model = model
        self._lam = as_vec3("lam", params.lam)
        self._a = as_vec3("a", params.a)
        self._w = as_vec3("w", params.w)
        self._delta = as_vec3("robust_boundary_layer", params.robust_boundary_layer)

    def initial_state(self) -> FsmccState:
        """θ = theta_initial on both compensated joints."""
        theta0 = tuple(float(v) for v in self.params.theta_initial)
        return FsmccState(theta=tuple(theta0 for _ in COMPENSATED_JOINTS))

    def update(
        self, t: float, state: FsmccState, ref: Setpoint, meas: Measurement, dt: float
    ) -> tuple[Vec3, FsmccState, Internals]:
        """Joint torque (N·m, N·m, N) from eq. 12 with θ, then one Euler step of eq. 11."""
        p = self.params
        terms = sliding_terms(self._lam, ref, meas)
        tau_model = model_torque(self.model, meas, ref, terms, p.gravity_at)
        f_hat = [0.0, 0.0, 0.0]
        new_theta: list[tuple[float, ...]] = []
        rate = dt / p.gamma
        bound = p.theta_bound
        for theta, joint in zip(state.theta, COMPENSATED_JOINTS, strict=True):
            xi = fuzzy_basis(meas.dq[joint], p.centres, p.width)
            f_hat[joint] = sum(th * x for th, x in zip(theta, xi, strict=True))
            s = terms.s[joint]
            new_theta.append(
                tuple(
                    max(-bound, min(bound, th - rate * s * x))
                    for th, x in zip(theta, xi, strict=True)
                )
            )
        tau = tuple(
            tau_model[i]
            - self._a[i] * terms.s[i]
            - self._w[i] * switch(terms.s[i], self._delta[i], p.robust)
            + f_hat[i]
            for i in range(3)
        )
        internals = Internals(
            e=terms.e, s=terms.s, f_hat=tuple(f_hat), theta=state.theta  # type: ignore[arg-type]
        )
        return tau, FsmccState(theta=tuple(new_theta)), internals  # type: ignore[return-value]
