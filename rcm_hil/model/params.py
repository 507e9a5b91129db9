"""Parameters of the controller's nominal RCM model (the estimate, not the plant's truth).

Numbers follow docs/rcm_model.md and the paper's Table I. The paper gives no centres of mass
or link inertias: the defaults below are the documented assumptions of
configs/plant/rcm_paper.yaml (the same numbers, typed in separately), so that the default
nominal model equals the default plant; configuration overrides them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from bench_common.config_fields import field_doc
from rcm_hil.model.linalg import as_vec3

# Table I: η per joint, J_m per motor (kg·m²); docs/rcm_model.md: lead of joint 7 (m/rev).
_TABLE_I_RATIO = (350.0, 370.0, 132.0)
_TABLE_I_MOTOR_INERTIA = (7.87e-6, 3.33e-6, 1.38e-6)
_JOINT7_LEAD = 0.1


def _reflected_inertia_table_i() -> tuple[float, float, float]:
    """N² J_m per joint: kg·m² for joints 5, 6 (N = η), kg for joint 7 (N = η·2π/lead)."""
    n = (_TABLE_I_RATIO[0], _TABLE_I_RATIO[1], _TABLE_I_RATIO[2] * 2.0 * math.pi / _JOINT7_LEAD)
    return (
        n[0] ** 2 * _TABLE_I_MOTOR_INERTIA[0],
        n[1] ** 2 * _TABLE_I_MOTOR_INERTIA[1],
        n[2] ** 2 * _TABLE_I_MOTOR_INERTIA[2],
    )


@dataclass(frozen=True, slots=True)
class LinkInertia:
    """Inertial parameters of one link, expressed in that link's DH frame."""

    mass: float = field(metadata=field_doc("link mass, kg", 0.0))
    com: tuple[float, ...] = field(
        metadata=field_doc("centre of mass in the link frame (x, y, z), m")
    )
    inertia: tuple[float, ...] = field(
        metadata=field_doc("principal inertia about the centre of mass (Ixx, Iyy, Izz), kg·m²")
    )

    def __post_init__(self) -> None:
        as_vec3("com", self.com)
        as_vec3("inertia", self.inertia)
        if min(self.inertia) < 0.0:
            raise ValueError("inertia components must be non-negative")


@dataclass(frozen=True, slots=True)
class ModelParams:
    """The controller's nominal model: geometry, inertia, gravity, drive inertia, mismatch."""

    d5: float = field(default=0.9715, metadata=field_doc("DH offset d of joint 5, m", 0.0))
    link5: LinkInertia = field(
        default=LinkInertia(3.0339, (0.0, 0.4858, 0.08), (0.24, 0.01, 0.24)),
        metadata=field_doc("link moved by joint 5 (Table I mass; c and I assumed)"),
    )
    link6: LinkInertia = field(
        default=LinkInertia(2.9139, (0.15, 0.0, -0.30), (0.04, 0.04, 0.006)),
        metadata=field_doc("link moved by joint 6 (Table I mass; c and I assumed)"),
    )
    link7: LinkInertia = field(
        default=LinkInertia(0.6684, (0.0, 0.0, -0.15), (0.009, 0.009, 0.0001)),
        metadata=field_doc("instrument carriage moved by joint 7 (Table I mass; c and I assumed)"),
    )
    gravity: tuple[float, ...] = field(
        default=(-9.8 * math.cos(math.pi / 6.0), 0.0, 4.9),  # 9.8·sin(π/6), exactly
        metadata=field_doc("gravity acceleration in the base frame, m/s² (paper §IV.A)"),
    )
    reflected_inertia: tuple[float, ...] = field(
        default=_reflected_inertia_table_i(),
        metadata=field_doc("N²·J_m per joint: kg·m² (5, 6), kg (7); paper eq. 1"),
    )
    viscous: tuple[float, ...] = field(
        default=(0.0, 0.0, 0.0),
        metadata=field_doc(
            "viscous friction the model knows, N·m·s/rad (5, 6), N·s/m (7); the paper "
            "treats friction as unknown, hence 0"
        ),
    )
    mass_scale: float = field(
        default=1.0,
        metadata=field_doc(
            "mismatch factor on every link mass and link inertia (0.8 = model 20 % "
            "light); drive inertia is not scaled",
            0.01,
            100.0,
        ),
    )

    def __post_init__(self) -> None:
        as_vec3("gravity", self.gravity)
        as_vec3("reflected_inertia", self.reflected_inertia)
        as_vec3("viscous", self.viscous)

    @property
    def links(self) -> tuple[LinkInertia, LinkInertia, LinkInertia]:
        """The three links with `mass_scale` applied (mass and inertia tensor)."""
        k = self.mass_scale
        return tuple(  # type: ignore[return-value]
            replace(link, mass=k * link.mass, inertia=tuple(k * i for i in link.inertia))
            for link in (self.link5, self.link6, self.link7)
        )
