"""Quintic point-to-point move with zero velocity and acceleration at both ends."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

from bench_common.config_fields import field_doc
from rcm_hil.joint_values import Setpoint
from rcm_hil.model.linalg import as_vec3


@dataclass(frozen=True, slots=True)
class QuinticParams:
    """Move from `start` to `goal` in `duration`, beginning at `start_time`; hold outside."""

    TYPE: ClassVar[str] = "quintic"

    start: tuple[float, ...] = field(
        default=(0.0, 0.0, 0.1), metadata=field_doc("initial position: rad (5, 6), m (7)")
    )
    goal: tuple[float, ...] = field(
        default=(0.3, -0.3, 0.12), metadata=field_doc("final position: rad (5, 6), m (7)")
    )
    duration: float = field(default=2.0, metadata=field_doc("duration of the move, s", 1e-6))
    start_time: float = field(default=0.5, metadata=field_doc("time the move begins, s", 0.0))

    def __post_init__(self) -> None:
        as_vec3("start", self.start)
        as_vec3("goal", self.goal)


class Quintic:
    """q_d = start + (goal − start)·(10u³ − 15u⁴ + 6u⁵), u = (t − t0)/T clamped to [0, 1].

    Peak speed 1.875·|goal − start|/T at u = ½.
    """

    __slots__ = ("params",)

    def __init__(self, params: QuinticParams) -> None:
        self.params = params

    def sample(self, t: float) -> Setpoint:
        """The set point at time t (s)."""
        p = self.params
        u = min(1.0, max(0.0, (t - p.start_time) / p.duration))
        shape = u**3 * (10.0 - 15.0 * u + 6.0 * u * u)
        moving = 0.0 < u < 1.0
        rate = 30.0 * u * u * (1.0 - u) ** 2 / p.duration if moving else 0.0
        accel = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / p.duration**2 if moving else 0.0
        delta = tuple(p.goal[j] - p.start[j] for j in range(3))
        return Setpoint(
            tuple(p.start[j] + delta[j] * shape for j in range(3)),  # type: ignore[arg-type]
            tuple(delta[j] * rate for j in range(3)),  # type: ignore[arg-type]
            tuple(delta[j] * accel for j in range(3)),  # type: ignore[arg-type]
        )

    def max_frequency_hz(self) -> tuple[float | None, float | None, float | None]:
        """A point-to-point move has no tone: checked on speed only."""
        return (None, None, None)


@dataclass(frozen=True, slots=True)
class QuinticSegment:
    """One joint's quintic q(τ) = Σ cᵢ τⁱ on τ ∈ [0, duration] (s) that meets given position,
    velocity and acceleration at both ends: the general case of `Quintic`'s rest-to-rest move,
    for a move that starts or ends in motion (the approach ends on a trajectory's first set
    point, at its velocity)."""

    coefficients: tuple[float, float, float, float, float, float]  # c0 … c5, SI units
    duration: float  # s

    @classmethod
    def between(
        cls, start: tuple[float, float, float], end: tuple[float, float, float], duration: float
    ) -> QuinticSegment:
        """From `start` = (q, q̇, q̈) at τ = 0 to `end` at τ = `duration` (s): rad, rad/s,
        rad/s² (m, m/s, m/s² for a prismatic joint)."""
        (q0, v0, a0), (q1, v1, a1), t = start, end, duration
        # What the τ³…τ⁵ terms must add at τ = t to the position, velocity and acceleration
        # of the quadratic start (q0 + v0 τ + a0 τ²/2): h, g, r; then a 3×3 solve in closed form.
        h = q1 - q0 - v0 * t - 0.5 * a0 * t * t
        g = (v1 - v0 - a0 * t) * t
        r = (a1 - a0) * t * t
        return cls(
            (
                q0,
                v0,
                0.5 * a0,
                (10.0 * h - 4.0 * g + 0.5 * r) / t**3,
                (-15.0 * h + 7.0 * g - r) / t**4,
                (6.0 * h - 3.0 * g + 0.5 * r) / t**5,
            ),
            duration,
        )

    def at(self, tau: float) -> tuple[float, float, float]:
        """(q, q̇, q̈) at τ (s), clamped to [0, duration]."""
        c0, c1, c2, c3, c4, c5 = self.coefficients
        x = min(max(tau, 0.0), self.duration)
        q = c0 + x * (c1 + x * (c2 + x * (c3 + x * (c4 + x * c5))))
        v = c1 + x * (2.0 * c2 + x * (3.0 * c3 + x * (4.0 * c4 + x * 5.0 * c5)))
        a = 2.0 * c2 + x * (6.0 * c3 + x * (12.0 * c4 + x * 20.0 * c5))
        return q, v, a
