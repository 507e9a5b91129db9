"""What the plant's sub-step loop reads, computed once per parameter set and control period.

`plant.step` runs at 1 kHz with ten or more sub-steps each; deriving ratios, reflected
inertias, damping, the current-loop exponentials and the rigid-body products from the nested
parameter dataclasses on every sub-step cost more than the physics itself. They are computed
here with the same expressions, so the integrator's floats do not change.
"""

from dataclasses import dataclass

from plant_emulator.params import (
    JointParams,
    LuGreFriction,
    PlantParams,
    StribeckFriction,
    motor_to_joint_ratio,
)
from plant_emulator.physics import friction, motor
from plant_emulator.physics.motor import CurrentLoopStep
from plant_emulator.physics.rigid_body import RigidBodyConstants, rigid_body_constants

_CACHE_SIZE = 64


@dataclass(frozen=True, slots=True)
class JointSubstep:
    """One joint's constants for sub-steps of h seconds. Joint side: N·m, rad (N, m for 7)."""

    ratio: float
    """N, motor rad per joint rad (per joint m)."""
    current_loop: CurrentLoopStep
    """The current loop's exact solution over h."""
    efficiency: float
    """Reducer efficiency, 1 = lossless."""
    rotor_inertia: float
    """Reflected rotor inertia N²·J_m, kg·m² (kg)."""
    diagonal: float
    """What the sub-step adds to H's diagonal: N²·J_m + h·(N²·B_m + implicit friction damping)."""
    friction_damping: float
    """The friction model's implicitly treated damping, N·m·s/rad (N·s/m)."""
    dry_level: float
    """Constant dry friction level, N·m (N); 0 for LuGre; unused when `stribeck` is set."""
    stribeck: StribeckFriction | None
    """The Stribeck model whose dry level depends on speed, if the joint has one."""
    lugre: LuGreFriction | None
    """The LuGre model, if the joint has one (its bristles are then integrated)."""
    brake_level: float
    """What a closed holding brake adds to the dry level: N·brake holding torque, N·m (N)."""
    q_min: float
    """Lower end stop, rad (m)."""
    q_max: float
    """Upper end stop, rad (m)."""


@dataclass(frozen=True, slots=True)
class SubstepConstants:
    """Everything the sub-step loop of one control period reads."""

    h: float
    """Sub-step, s."""
    substeps: int
    """Sub-steps per control period, 1."""
    rigid_body: RigidBodyConstants
    joints: tuple[JointSubstep, JointSubstep, JointSubstep]


def _joint(joint: JointParams, h: float) -> JointSubstep:
    ratio = motor_to_joint_ratio(joint)
    model = joint.friction
    rotor_inertia = ratio**2 * joint.motor.rotor_inertia
    damping = ratio**2 * joint.motor.viscous + friction.implicit_damping(model)
    return JointSubstep(
        ratio=ratio,
        current_loop=motor.current_loop_step(joint.motor, h),
        efficiency=joint.reducer.efficiency,
        rotor_inertia=rotor_inertia,
        diagonal=rotor_inertia + h * damping,
        friction_damping=friction.implicit_damping(model),
        dry_level=friction.dry_level(model, 0.0),
        stribeck=model if isinstance(model, StribeckFriction) else None,
        lugre=model if isinstance(model, LuGreFriction) else None,
        brake_level=ratio * joint.motor.brake_holding_torque,
        q_min=joint.q_min,
        q_max=joint.q_max,
    )


def _build(params: PlantParams, dt: float) -> SubstepConstants:
    h = dt / params.substeps
    j5, j6, j7 = (_joint(joint, h) for joint in params.joints)
    return SubstepConstants(
        h=h, substeps=params.substeps, rigid_body=rigid_body_constants(params), joints=(j5, j6, j7)
    )


# Keyed by the parameter object's identity: hashing the nested dataclasses would cost more than
# a sub-step. The entry keeps its PlantParams alive, so no other object can take over its id
# while the entry exists.
_cache: dict[tuple[int, float], tuple[PlantParams, SubstepConstants]] = {}


def substep_constants(params: PlantParams, dt: float) -> SubstepConstants:
    """The sub-step constants for a parameter set and a control period dt (s), memoised."""
    key = (id(params), dt)
    entry = _cache.get(key)
    if entry is None:
        if len(_cache) >= _CACHE_SIZE:
            _cache.clear()
        entry = _cache[key] = (params, _build(params, dt))
    return entry[1]
