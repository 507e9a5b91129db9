"""Multi-sine: one shared set of tones, scaled per joint (identification-style excitation)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

from bench_common.config_fields import field_doc
from rcm_hil.joint_values import Setpoint
from rcm_hil.model.linalg import as_vec3


@dataclass(frozen=True, slots=True)
class MultisineParams:
    """q_d_j = offset_j + scale_j Σ_k w_k sin(2π f_k t + φ_k)."""

    TYPE: ClassVar[str] = "multisine"

    frequencies_hz: tuple[float, ...] = field(
        default=(0.1, 0.3, 0.7), metadata=field_doc("tone frequencies f_k, Hz", 0.0)
    )
    weights: tuple[float, ...] = field(
        default=(0.6, 0.3, 0.1), metadata=field_doc("relative tone amplitudes w_k, 1")
    )
    phases: tuple[float, ...] = field(
        default=(0.0, 1.0, 2.0), metadata=field_doc("tone phases φ_k, rad")
    )
    scale: tuple[float, ...] = field(
        default=(0.3, 0.3, 0.015), metadata=field_doc("per-joint amplitude: rad (5, 6), m (7)")
    )
    offset: tuple[float, ...] = field(
        default=(0.0, 0.0, 0.1), metadata=field_doc("centre of the motion: rad (5, 6), m (7)")
    )

    def __post_init__(self) -> None:
        as_vec3("scale", self.scale)
        as_vec3("offset", self.offset)
        n = len(self.frequencies_hz)
        if n == 0 or len(self.weights) != n or len(self.phases) != n:
            raise ValueError("frequencies_hz, weights and phases need the same, non-zero length")


class Multisine:
    """The multi-sine of `MultisineParams`."""

    __slots__ = ("params",)

    def __init__(self, params: MultisineParams) -> None:
        self.params = params

    def sample(self, t: float) -> Setpoint:
        """The set point at time t (s)."""
        p = self.params
        y = dy = ddy = 0.0
        for f, w, phi in zip(p.frequencies_hz, p.weights, p.phases, strict=True):
            omega = 2.0 * math.pi * f
            s, c = math.sin(omega * t + phi), math.cos(omega * t + phi)
            y += w * s
            dy += w * omega * c
            ddy -= w * omega * omega * s
        return Setpoint(
            tuple(p.offset[j] + p.scale[j] * y for j in range(3)),  # type: ignore[arg-type]
            tuple(p.scale[j] * dy for j in range(3)),  # type: ignore[arg-type]
            tuple(p.scale[j] * ddy for j in range(3)),  # type: ignore[arg-type]
        )

    def max_frequency_hz(self) -> tuple[float | None, float | None, float | None]:
        """The highest tone with a non-zero weight on every joint that moves."""
        p = self.params
        top = max(
            (f for f, w in zip(p.frequencies_hz, p.weights, strict=True) if w != 0.0), default=0.0
        )
        return tuple(top if p.scale[j] != 0.0 else 0.0 for j in range(3))  # type: ignore[return-value]
