"""Per-joint sinusoid q_d = offset + A sin(2π f t + φ)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

from bench_common.config_fields import field_doc
from rcm_hil.joint_values import Setpoint
from rcm_hil.model.linalg import as_vec3


@dataclass(frozen=True, slots=True)
class SinusoidParams:
    """Default: 0.3 rad at 0.25 Hz on joints 5, 6 (peak 0.47 rad/s, under π/3) and 15 mm at
    0.25 Hz on joint 7 (peak 23.6 mm/s; 20 mm would reach 31.4 mm/s, over the 30 mm/s limit),
    around the plant's rest position so the run starts without a position step."""

    TYPE: ClassVar[str] = "sinusoid"

    amplitude: tuple[float, ...] = field(
        default=(0.3, 0.3, 0.015), metadata=field_doc("amplitude A: rad (5, 6), m (7)")
    )
    frequency_hz: tuple[float, ...] = field(
        default=(0.25, 0.25, 0.25), metadata=field_doc("frequency f per joint, Hz", 0.0)
    )
    phase: tuple[float, ...] = field(
        default=(0.0, 0.0, 0.0), metadata=field_doc("phase φ per joint, rad")
    )
    offset: tuple[float, ...] = field(
        default=(0.0, 0.0, 0.1), metadata=field_doc("centre of the motion: rad (5, 6), m (7)")
    )

    def __post_init__(self) -> None:
        for name in ("amplitude", "frequency_hz", "phase", "offset"):
            as_vec3(name, getattr(self, name))


class Sinusoid:
    """q_d_j(t) = offset_j + A_j sin(ω_j t + φ_j), ω_j = 2π f_j."""

    __slots__ = ("params",)

    def __init__(self, params: SinusoidParams) -> None:
        self.params = params

    def sample(self, t: float) -> Setpoint:
        """The set point at time t (s)."""
        p = self.params
        q, dq, ddq = [], [], []
        for j in range(3):
            w = 2.0 * math.pi * p.frequency_hz[j]
            s, c = math.sin(w * t + p.phase[j]), math.cos(w * t + p.phase[j])
            a = p.amplitude[j]
            q.append(p.offset[j] + a * s)
            dq.append(a * w * c)
            ddq.append(-a * w * w * s)
        return Setpoint(tuple(q), tuple(dq), tuple(ddq))  # type: ignore[arg-type]

    def max_frequency_hz(self) -> tuple[float | None, float | None, float | None]:
        """f per joint (0 where the amplitude is 0)."""
        p = self.params
        return tuple(  # type: ignore[return-value]
            p.frequency_hz[j] if p.amplitude[j] != 0.0 else 0.0 for j in range(3)
        )
