"""Parameters of the emulated RCM plant (truth side): links, motors, reducers, friction, encoders.

Every field carries `metadata["doc"]` (what it is, its unit) and, where a range makes physical
sense, `metadata["min"]` / `metadata["max"]`, so that the generic strict YAML loader can check
`configs/plant/*.yaml` against these classes. `default_plant_params()` returns the defaults of
docs/rcm_model.md and `configs/plant/rcm_paper.yaml` mirrors them field by field.

Joint order is 5, 6, 7 (index 0, 1, 2). "Joint side" quantities are N·m, rad, rad/s for the
rotary joints 5 and 6 and N, m, m/s for the prismatic joint 7.
"""

import math
from dataclasses import dataclass, field
from typing import ClassVar

from bench_common.config_fields import field_doc

Vec3 = tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class LinkParams:
    """Inertial parameters of one link, expressed in its DH frame (frame i after A_1 … A_i)."""

    mass: float = field(metadata=field_doc("link mass, kg", low=0.0))
    com: Vec3 = field(metadata=field_doc("centre of mass in frame i, m"))
    inertia: Vec3 = field(
        metadata=field_doc(
            "principal moments (Ixx, Iyy, Izz) about the centre of mass along the axes"
            " of frame i, kg·m²"
        )
    )

    def __post_init__(self) -> None:
        if min(self.inertia) < 0.0:
            raise ValueError(f"link inertia must be non-negative, got {self.inertia}")
        ixx, iyy, izz = self.inertia
        # A rigid body's principal moments obey the triangle inequality; violating it means the
        # numbers cannot belong to any physical mass distribution.
        if ixx > iyy + izz or iyy > ixx + izz or izz > ixx + iyy:
            raise ValueError(f"link inertia {self.inertia} violates the triangle inequality")


@dataclass(frozen=True, slots=True)
class MotorParams:
    """Servo motor with its drive's current loop (motor side)."""

    torque_constant: float = field(metadata=field_doc("torque constant k_t, N·m/A", low=1e-6))
    rotor_inertia: float = field(metadata=field_doc("rotor inertia J_m, kg·m²", low=0.0))
    viscous: float = field(metadata=field_doc("rotor viscous friction B_m, N·m·s/rad", low=0.0))
    current_time_constant: float = field(
        metadata=field_doc(
            "first-order lag of the current (torque) loop, s; 0 = ideal", low=0.0, high=0.1
        )
    )
    peak_torque: float = field(
        metadata=field_doc("peak motor torque the current loop can produce, N·m", low=1e-9)
    )
    brake_holding_torque: float = field(
        default=0.0,
        metadata=field_doc(
            "static torque the motor's spring-applied holding brake holds once its "
            "drive has closed it, motor N·m; 0 = no brake",
            low=0.0,
        ),
    )


@dataclass(frozen=True, slots=True)
class ReducerParams:
    """Harmonic reducer, plus the screw of the prismatic joint."""

    ratio: float = field(metadata=field_doc("reduction ratio η, motor rad per output rad", low=1.0))
    efficiency: float = field(
        metadata=field_doc(
            "mechanical efficiency when the motor drives the load, 1 = lossless", low=0.01, high=1.0
        )
    )
    lead: float = field(
        metadata=field_doc(
            "joint travel per reducer output revolution, m; 0 for a rotary joint", low=0.0
        )
    )
    stiffness: float = field(
        metadata=field_doc(
            "torsional stiffness at the output, N·m/rad (N/m for joint 7); 0 = rigid", low=0.0
        )
    )
    backlash: float = field(
        metadata=field_doc(
            "total play at the output, rad (m for joint 7); only with stiffness > 0", low=0.0
        )
    )

    def __post_init__(self) -> None:
        if self.backlash > 0.0 and self.stiffness == 0.0:
            raise ValueError("backlash needs a compliant reducer (stiffness > 0)")


@dataclass(frozen=True, slots=True)
class CoulombViscousFriction:
    """The paper's friction: F = viscous·q̇ + coulomb·sgn(q̇); at rest it holds up to coulomb."""

    TYPE: ClassVar[str] = "coulomb_viscous"
    coulomb: float = field(metadata=field_doc("Coulomb level F_c, N·m (N for joint 7)", low=0.0))
    viscous: float = field(
        metadata=field_doc("viscous coefficient, N·m·s/rad (N·s/m for joint 7)", low=0.0)
    )


@dataclass(frozen=True, slots=True)
class _StribeckLevels:
    """The levels of the Stribeck curve F_c + (F_s − F_c)·exp(−|q̇/v_s|^δ) and the viscous
    coefficient: what StribeckFriction and LuGre's steady state share."""

    _MODEL: ClassVar[str]
    coulomb: float = field(metadata=field_doc("Coulomb level F_c, N·m (N for joint 7)", low=0.0))
    static: float = field(
        metadata=field_doc("breakaway (static) level F_s ≥ F_c, N·m (N)", low=0.0)
    )
    stribeck_velocity: float = field(
        metadata=field_doc("Stribeck velocity v_s, rad/s (m/s for joint 7)", low=1e-9)
    )
    viscous: float = field(
        metadata=field_doc(
            "viscous coefficient (LuGre's σ2), N·m·s/rad (N·s/m for joint 7)", low=0.0
        )
    )

    def __post_init__(self) -> None:
        if self.static < self.coulomb:
            raise ValueError(f"{self._MODEL} static level must be at least the Coulomb level")


_SHAPE_DOC = field_doc("Stribeck exponent δ, 1", low=0.1, high=10.0)


@dataclass(frozen=True, slots=True)
class StribeckFriction(_StribeckLevels):
    """F = (F_c + (F_s − F_c)·exp(−|q̇/v_s|^δ))·sgn(q̇) + viscous·q̇; holds up to F_s at rest."""

    TYPE: ClassVar[str] = "stribeck"
    _MODEL: ClassVar[str] = "Stribeck"
    shape: float = field(default=2.0, metadata=_SHAPE_DOC)


@dataclass(frozen=True, slots=True)
class LuGreFriction(_StribeckLevels):
    """LuGre bristle model; its steady state equals StribeckFriction with the same levels."""

    TYPE: ClassVar[str] = "lugre"
    _MODEL: ClassVar[str] = "LuGre"
    bristle_stiffness: float = field(
        metadata=field_doc("bristle stiffness σ0, N·m/rad (N/m for joint 7)", low=1e-9)
    )
    bristle_damping: float = field(
        metadata=field_doc("bristle damping σ1, N·m·s/rad (N·s/m for joint 7)", low=0.0)
    )
    shape: float = field(default=2.0, metadata=_SHAPE_DOC)


FrictionParams = CoulombViscousFriction | StribeckFriction | LuGreFriction


@dataclass(frozen=True, slots=True)
class EncoderParams:
    """Incremental encoder on the motor shaft."""

    counts_per_rev: int = field(
        metadata=field_doc("counts per motor revolution after quadrature decoding, 1", low=1)
    )


@dataclass(frozen=True, slots=True)
class JointParams:
    """One joint: motor, reducer, joint-side friction, encoder and mechanical range."""

    motor: MotorParams = field(metadata=field_doc("servo motor and current loop"))
    reducer: ReducerParams = field(metadata=field_doc("harmonic reducer (and screw for joint 7)"))
    friction: FrictionParams = field(metadata=field_doc("joint-side friction model"))
    encoder: EncoderParams = field(metadata=field_doc("motor-side incremental encoder"))
    q_min: float = field(metadata=field_doc("lower mechanical end stop, rad (m for joint 7)"))
    q_max: float = field(metadata=field_doc("upper mechanical end stop, rad (m for joint 7)"))

    def __post_init__(self) -> None:
        if not self.q_min < self.q_max:
            raise ValueError(f"q_min {self.q_min} must be below q_max {self.q_max}")


@dataclass(frozen=True, slots=True)
class PlantParams:
    """The whole emulated RCM: rigid body (Table I), drives, integration and sensing settings."""

    links: tuple[LinkParams, LinkParams, LinkParams] = field(
        metadata=field_doc("links 1, 2, 3 (joints 5, 6, 7)")
    )
    d5: float = field(metadata=field_doc("DH offset d of joint 5 (Table I), m", low=0.0))
    gravity: Vec3 = field(metadata=field_doc("gravity acceleration in the base frame, m/s²"))
    joints: tuple[JointParams, JointParams, JointParams] = field(
        metadata=field_doc("joints 5, 6, 7")
    )
    substeps: int = field(
        metadata=field_doc("fixed integration sub-steps per control period, 1", low=1, high=1000)
    )
    velocity_filter_time_constant: float = field(
        metadata=field_doc(
            "first-order filter on the drive's measured motor velocity, s; 0 = off",
            low=0.0,
            high=1.0,
        )
    )
    q0: Vec3 = field(metadata=field_doc("initial joint position, rad, rad, m"))

    def __post_init__(self) -> None:
        for index, (q, joint) in enumerate(zip(self.q0, self.joints, strict=True)):
            if not joint.q_min <= q <= joint.q_max:
                raise ValueError(f"q0[{index}] = {q} lies outside [{joint.q_min}, {joint.q_max}]")


def motor_to_joint_ratio(joint: JointParams) -> float:
    """N of docs/rcm_model.md: motor rad per joint rad (rotary) or per joint metre (prismatic)."""
    reducer = joint.reducer
    if reducer.lead == 0.0:
        return reducer.ratio
    return reducer.ratio * 2.0 * math.pi / reducer.lead


# 9.8·sin(π/6) is 4.9 exactly; the float expression would round it to 4.8999999999999995.
PAPER_GRAVITY: Vec3 = (-9.8 * math.cos(math.pi / 6.0), 0.0, 4.9)
"""The paper's "gravity vector" [−cos(π/6), 0, sin(π/6)]·9.8 m/s² in the base frame (§IV.A)."""


def _drive(
    ratio: float,
    rotor_inertia: float,
    rated_torque: float,
    torque_constant: float,
    lead: float,
    friction: FrictionParams,
    q_min: float,
    q_max: float,
) -> JointParams:
    """A joint with the defaults shared by the three drives (see configs/plant/rcm_paper.yaml)."""
    return JointParams(
        motor=MotorParams(
            torque_constant=torque_constant,
            rotor_inertia=rotor_inertia,
            viscous=0.0,
            current_time_constant=1.0e-4,
            peak_torque=2.5 * rated_torque,
            brake_holding_torque=2.0 * rated_torque,
        ),
        reducer=ReducerParams(ratio=ratio, efficiency=1.0, lead=lead, stiffness=0.0, backlash=0.0),
        friction=friction,
        encoder=EncoderParams(counts_per_rev=4096),
        q_min=q_min,
        q_max=q_max,
    )


def default_plant_params() -> PlantParams:
    """The documented defaults: Table I, the paper's friction and gravity, assumed link data.

    Each assumption is explained beside its value in configs/plant/rcm_paper.yaml.
    """
    return PlantParams(
        links=(
            LinkParams(mass=3.0339, com=(0.0, 0.4858, 0.08), inertia=(0.24, 0.01, 0.24)),
            LinkParams(mass=2.9139, com=(0.15, 0.0, -0.30), inertia=(0.04, 0.04, 0.006)),
            LinkParams(mass=0.6684, com=(0.0, 0.0, -0.15), inertia=(0.009, 0.009, 0.0001)),
        ),
        d5=0.9715,
        gravity=PAPER_GRAVITY,
        joints=(
            _drive(
                350.0,
                7.87e-6,
                0.2,
                0.05,
                0.0,
                CoulombViscousFriction(coulomb=6.0, viscous=15.0),
                -math.pi / 2.0,
                math.pi / 2.0,
            ),
            _drive(
                370.0,
                3.33e-6,
                0.2,
                0.05,
                0.0,
                CoulombViscousFriction(coulomb=6.0, viscous=15.0),
                -math.pi / 3.0,
                math.pi / 3.0,
            ),
            _drive(
                132.0,
                1.38e-6,
                0.05,
                0.025,
                0.1,
                CoulombViscousFriction(coulomb=0.5, viscous=2.0),
                0.0,
                0.25,
            ),
        ),
        substeps=10,
        velocity_filter_time_constant=1.0e-3,
        q0=(0.0, 0.0, 0.1),
    )
