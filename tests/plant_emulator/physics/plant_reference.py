"""Closed forms the plant's integrator is checked against (test code only: the plant writes
these expressions out in its sub-step loop, or never needs them).

Units as in plant_emulator.physics: N·m, rad/s for joints 5, 6; N, m/s for joint 7; J.
"""

import math

import dh_reference
import numpy as np
import rigid_body_reference

from plant_emulator.params import (
    CoulombViscousFriction,
    LuGreFriction,
    PlantParams,
    ReducerParams,
    StribeckFriction,
    motor_to_joint_ratio,
)
from plant_emulator.physics import friction
from plant_emulator.physics.plant import PlantState


def joint_torque(
    motor_torque: float, joint_velocity: float, ratio: float, reducer: ReducerParams
) -> float:
    """Joint-side torque (N·m or N) of a motor torque (N·m) at a joint velocity: e·N·τ_m
    driving the load, N·τ_m/e back-driven (plant_emulator.physics.reducer's docstring)."""
    ideal = ratio * motor_torque
    if reducer.efficiency == 1.0:
        return ideal
    if motor_torque * joint_velocity < 0.0:
        return ideal / reducer.efficiency
    return ideal * reducer.efficiency


def steady_state_friction(
    model: CoulombViscousFriction | StribeckFriction, velocity: float
) -> float:
    """Friction while sliding at a constant velocity (the Stribeck curve); 0 at q̇ = 0."""
    if velocity == 0.0:
        return 0.0
    level = friction.dry_level(model, abs(velocity))
    return math.copysign(level, velocity) + model.viscous * velocity


def lugre_force(model: LuGreFriction, velocity: float, bristle: float) -> float:
    """F = σ0·z + σ1·ż + σ2·q̇ at the given velocity and bristle deflection."""
    return (
        friction.lugre_bristle_explicit(model, velocity, bristle)
        + friction.implicit_damping(model) * velocity
    )


def mechanical_energy(state: PlantState, params: PlantParams) -> float:
    """Kinetic energy of links and rotors plus gravitational potential, J."""
    dq = np.array(state.dq)
    links = 0.5 * dq @ np.array(rigid_body_reference.inertia_matrix(state.q, params)) @ dq
    rotors = sum(
        0.5 * motor_to_joint_ratio(j) ** 2 * j.motor.rotor_inertia * v**2
        for j, v in zip(params.joints, state.dq, strict=True)
    )
    return float(links + rotors + dh_reference.potential_energy(state.q, params))
