"""Classical sliding-mode controller, paper eq. 6, with eq. 9's boundary layer.

τ = M̂ q̈_r + Ĉ q̇_r + Ĝ − A s − K sat(s/Δ)   (or K sgn(s)).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

from bench_common.config_fields import field_doc
from rcm_hil.controllers.base import Internals
from rcm_hil.controllers.sliding import GravityAt, Switching, sliding_terms, switch
from rcm_hil.joint_values import Measurement, Setpoint, Vec3
from rcm_hil.model.linalg import as_vec3
from rcm_hil.model.nominal import NominalModel


@dataclass(frozen=True, slots=True)
class SmcParams:
    """Gains of the SMC. λ and A are Table II's; the paper gives no K or Δ for its SMC."""

    TYPE: ClassVar[str] = "smc"

    lam: tuple[float, ...] = field(
        default=(10.0, 10.0, 10.0),
        metadata=field_doc("λ, slope of the sliding surface s = ė + λe, 1/s", 0.0),
    )
    a: tuple[float, ...] = field(
        default=(20.0, 20.0, 20.0),
        metadata=field_doc("A (Table II's Λ), gain on s: N·m·s/rad (5, 6), N·s/m (7)", 0.0),
    )
    k: tuple[float, ...] = field(
        default=(1.5, 1.5, 1.5),
        metadata=field_doc(
            "K, switching gain: N·m (5, 6), N (7); default = Table II's robust gain W "
            "so that SMC and FSMCC differ only by the friction estimate",
            0.0,
        ),
    )
    switching: Switching = field(
        default="sat", metadata=field_doc("'sat' (eq. 9 boundary layer) or 'sgn' (eq. 6)")
    )
    boundary_layer: tuple[float, ...] = field(
        default=(0.1, 0.1, 0.1),
        metadata=field_doc("Δ, boundary-layer thickness of eq. 9 on s: rad/s (5, 6), m/s (7)", 0.0),
    )
    gravity_at: GravityAt = field(
        default="measured", metadata=field_doc("evaluate Ĝ at the measured q (eq. 6) or at q_d")
    )

    def __post_init__(self) -> None:
        for name in ("lam", "a", "k", "boundary_layer"):
            as_vec3(name, getattr(self, name))


class SlidingModeController:
    """Eq. 6; stateless, so its state is None."""

    Params = SmcParams  # what the registry reads from the entry point
    __slots__ = ("_a", "_delta", "_gravity_at_setpoint", "_k", "_lam", "model", "params")

    def __init__(self, params: SmcParams, model: NominalModel) -> None:
        self.params = params
        self.model = model
        self._lam = as_vec3("lam", params.lam)
        self._a = as_vec3("a", params.a)
        self._k = as_vec3("k", params.k)
        self._delta = as_vec3("boundary_layer", params.boundary_layer)
        self._gravity_at_setpoint = params.gravity_at == "desired"

    def initial_state(self) -> None:
        """SMC keeps no state."""
        return None

    def update(
        self, t: float, state: None, ref: Setpoint, meas: Measurement, dt: float
    ) -> tuple[Vec3, None, Internals]:
        """Joint torque (N·m, N·m, N) from eq. 6; t (s) and dt (s) are unused."""
        e, s, dq_r, ddq_r = sliding_terms(self._lam, ref, meas)
        t5, t6, t7 = self.model.reference_torque(
            meas.q, meas.dq, dq_r, ddq_r, ref.q if self._gravity_at_setpoint else None
        )
        s5, s6, s7 = s
        a5, a6, a7 = self._a
        k5, k6, k7 = self._k
        bl5, bl6, bl7 = self._delta
        kind = self.params.switching
        tau = (
            t5 - a5 * s5 - k5 * switch(s5, bl5, kind),
            t6 - a6 * s6 - k6 * switch(s6, bl6, kind),
            t7 - a7 * s7 - k7 * switch(s7, bl7, kind),
        )
        return tau, None, Internals(e=e, s=s)
