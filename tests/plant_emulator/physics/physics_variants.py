"""Parameter variants of the default plant used by the physics tests."""

import dataclasses

from plant_emulator.params import (
    CoulombViscousFriction,
    FrictionParams,
    PlantParams,
    default_plant_params,
)

NO_FRICTION = CoulombViscousFriction(coulomb=0.0, viscous=0.0)


def with_joints(params: PlantParams, **changes_per_joint) -> PlantParams:
    """Apply the same JointParams field changes to all three joints."""
    joints = tuple(dataclasses.replace(joint, **changes_per_joint) for joint in params.joints)
    return dataclasses.replace(params, joints=joints)


def with_friction(params: PlantParams, models: tuple[FrictionParams, ...]) -> PlantParams:
    joints = tuple(
        dataclasses.replace(joint, friction=model)
        for joint, model in zip(params.joints, models, strict=True)
    )
    return dataclasses.replace(params, joints=joints)


def with_motor(params: PlantParams, **changes) -> PlantParams:
    joints = tuple(
        dataclasses.replace(joint, motor=dataclasses.replace(joint.motor, **changes))
        for joint in params.joints
    )
    return dataclasses.replace(params, joints=joints)


def lossless(params: PlantParams | None = None) -> PlantParams:
    """Default plant with friction, rotor damping and reducer losses switched off."""
    params = default_plant_params() if params is None else params
    params = with_friction(params, (NO_FRICTION,) * 3)
    return with_motor(params, viscous=0.0)


def weightless(params: PlantParams) -> PlantParams:
    return dataclasses.replace(params, gravity=(0.0, 0.0, 0.0))
