"""The interface every joint-space controller implements, and what it computes on the way.

It takes a `Setpoint` and a `Measurement` (:mod:`rcm_hil.joint_values`, in joint order 5, 6,
7, SI units) and returns a torque command τ (N·m, N·m, N).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, TypeVar

from rcm_hil.joint_values import Measurement, Setpoint, Vec3


@dataclass(frozen=True, slots=True)
class Internals:
    """What a controller computed on the way, for telemetry.

    e: tracking error q − q_d; s: sliding variable ė + λe (PID: the filtered error rate ė_f);
    f_hat: friction estimate F̂ per joint (FSMCC only); theta: adaptive fuzzy consequents per
    compensated joint (FSMCC only).
    """

    e: Vec3
    s: Vec3
    f_hat: Vec3 | None = None
    theta: tuple[tuple[float, ...], ...] | None = None


S = TypeVar("S")


class Controller(Protocol[S]):
    """A pure discrete-time controller: the object holds only frozen parameters and the model.

    `update` must return the same outputs for the same inputs; everything that evolves lives in
    the state value S it returns.
    """

    def initial_state(self) -> S:
        """The state before the first update."""
        ...

    def update(
        self, t: float, state: S, ref: Setpoint, meas: Measurement, dt: float
    ) -> tuple[Vec3, S, Internals]:
        """One control period: time t (s), period dt (s) → joint torque command, next state."""
        ...
