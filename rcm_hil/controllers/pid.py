"""PID baseline: filtered derivative, conditional-integration anti-windup, output limit.

τ = −(K_p e + K_i ∫e dt + K_d ė_f) [+ Ĝ(q)], with ė_f = ė low-pass filtered (time constant
T_f) and the output clamped to ±tau_max. The integrator stops while the output is saturated
and the error would drive it further into saturation, so it never winds up.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

from bench_common.config_fields import field_doc
from rcm_hil.controllers.base import Internals
from rcm_hil.joint_values import Measurement, Setpoint, Vec3
from rcm_hil.model.linalg import ZERO3, as_vec3
from rcm_hil.model.nominal import NominalModel


@dataclass(frozen=True, slots=True)
class PidParams:
    """PID gains placed on the nominal model (the paper's Table II has none for a PID).

    Each joint i is taken as the decoupled double integrator M̂ᵢᵢ q̈ = τ of the nominal model
    at the plant's start pose q = (0, 0, 0.1 m): M̂ᵢᵢ includes the reflected motor inertia
    N²J_m (docs/rcm_model.md), 1.0652 kg·m², 0.83436 kg·m², 95.595 kg. With the PID the error
    obeys M̂ᵢᵢ s³ + K_d s² + K_p s + K_i = 0; all three poles at −p (critically damped, no
    integral pole left slow to creep) give K_p = 3M̂ᵢᵢp², K_i = M̂ᵢᵢp³, K_d = 3M̂ᵢᵢp.
    p gives the error dynamics the bandwidth of the sliding surface of Table II: s = ė + λe
    filters s into e through 1/(s + λ), −3 dB at λ = 10 rad/s; a triple pole 1/(1 + s/p)³ is
    −3 dB at λ for p = λ/√(2^(1/3) − 1) = 19.615 rad/s (a triple pole at λ itself would halve
    the bandwidth). The derivative low-pass sits a decade above: T_f = 1/(10p) = 5.0982 ms.
    Gravity is left to the integrator (no model term), as a plain PID.
    tests/rcm_hil/controllers/test_pid_tuning.py recomputes these numbers from the model."""

    TYPE: ClassVar[str] = "pid"

    kp: tuple[float, ...] = field(
        default=(1229.4, 963.02, 110340.0),
        metadata=field_doc("proportional gain: N·m/rad (5, 6), N/m (7)", 0.0),
    )
    ki: tuple[float, ...] = field(
        default=(8038.0, 6296.4, 721390.0),
        metadata=field_doc("integral gain: N·m/(rad·s) (5, 6), N/(m·s) (7)", 0.0),
    )
    kd: tuple[float, ...] = field(
        default=(62.678, 49.097, 5625.2),
        metadata=field_doc("derivative gain: N·m·s/rad (5, 6), N·s/m (7)", 0.0),
    )
    derivative_filter: float = field(
        default=0.0050982,
        metadata=field_doc("time constant T_f of the derivative low-pass, s (0: unfiltered)", 0.0),
    )
    tau_max: tuple[float, ...] = field(
        default=(140.0, 148.0, 829.0),
        metadata=field_doc(
            "output limit: N·m (5, 6), N (7); default = 2000 ‰ of the rated "
            "motor torque through each transmission (docs/rcm_model.md)",
            0.0,
        ),
    )
    gravity_compensation: bool = field(
        default=False, metadata=field_doc("add the nominal model's Ĝ(q) to the output")
    )

    def __post_init__(self) -> None:
        for name in ("kp", "ki", "kd", "tau_max"):
            as_vec3(name, getattr(self, name))


@dataclass(frozen=True, slots=True)
class PidState:
    """Integral of e (rad·s, m·s) and the filtered error rate ė_f (rad/s, m/s)."""

    integral: Vec3
    de_filtered: Vec3
    started: bool


class PidController:
    """The PID baseline."""

    Params = PidParams  # what the registry reads from the entry point
    __slots__ = ("_kd", "_ki", "_kp", "_tau_max", "model", "params")

    def __init__(self, params: PidParams, model: NominalModel) -> None:
        self.params = params
        self.model = model
        self._kp = as_vec3("kp", params.kp)
        self._ki = as_vec3("ki", params.ki)
        self._kd = as_vec3("kd", params.kd)
        self._tau_max = as_vec3("tau_max", params.tau_max)

    def initial_state(self) -> PidState:
        """Empty integrator; the filter starts at the first measured error rate."""
        return PidState(integral=ZERO3, de_filtered=ZERO3, started=False)

    def update(
        self, t: float, state: PidState, ref: Setpoint, meas: Measurement, dt: float
    ) -> tuple[Vec3, PidState, Internals]:
        """Joint torque (N·m, N·m, N); dt (s) drives the integrator and the filter."""
        p = self.params
        e = tuple(meas.q[i] - ref.q[i] for i in range(3))
        de = tuple(meas.dq[i] - ref.dq[i] for i in range(3))
        if state.started:
            # backward-Euler first-order low-pass: stable for every dt and T_f
            alpha = dt / (p.derivative_filter + dt) if p.derivative_filter > 0.0 else 1.0
            de_f = tuple(
                state.de_filtered[i] + alpha * (de[i] - state.de_filtered[i]) for i in range(3)
            )
        else:
            de_f = de
        bias = self.model.G(meas.q) if p.gravity_compensation else ZERO3
        tau: list[float] = []
        integral: list[float] = []
        for i in range(3):
            unclamped = bias[i] - (
                self._kp[i] * e[i] + self._ki[i] * state.integral[i] + self._kd[i] * de_f[i]
            )
            limit = self._tau_max[i]
            out = max(-limit, min(limit, unclamped))
            # integrating e pushes τ towards −e: hold it when that deepens the saturation
            winding_up = out != unclamped and (unclamped > 0.0) == (e[i] < 0.0)
            integral.append(state.integral[i] if winding_up else state.integral[i] + e[i] * dt)
            tau.append(out)
        new_state = PidState(
            integral=tuple(integral),
            de_filtered=de_f,
            started=True,  # type: ignore[arg-type]
        )
        internals = Internals(e=e, s=de_f)  # type: ignore[arg-type]
        return tuple(tau), new_state, internals  # type: ignore[return-value]
