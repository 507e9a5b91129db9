"""Friction models: the Stribeck curve, LuGre's steady state, and breakaway in the plant."""

import dataclasses
import math

import plant_reference
import pytest
from physics_variants import NO_FRICTION, weightless, with_friction

from plant_emulator.params import (
    CoulombViscousFriction,
    LuGreFriction,
    StribeckFriction,
    default_plant_params,
    motor_to_joint_ratio,
)
from plant_emulator.physics import friction, plant

STRIBECK = StribeckFriction(coulomb=6.0, static=8.0, stribeck_velocity=0.01, viscous=15.0)
LUGRE = LuGreFriction(
    coulomb=6.0,
    static=8.0,
    stribeck_velocity=0.01,
    viscous=15.0,
    bristle_stiffness=1.0e4,
    bristle_damping=100.0,
)
DT = 1.0e-3


def test_paper_friction_is_15_qdot_plus_6_sign() -> None:
    paper = default_plant_params().joints[0].friction
    for v in (-0.5, -0.01, 0.02, 0.4):
        assert plant_reference.steady_state_friction(paper, v) == pytest.approx(
            15.0 * v + 6.0 * math.copysign(1.0, v), rel=1e-15
        )


def test_stribeck_curve_falls_from_static_to_coulomb_level() -> None:
    vs = STRIBECK.stribeck_velocity
    assert plant_reference.steady_state_friction(STRIBECK, 1e-12) == pytest.approx(8.0, abs=1e-9)
    assert plant_reference.steady_state_friction(STRIBECK, vs) == pytest.approx(
        6.0 + 2.0 * math.exp(-1.0) + 15.0 * vs, rel=1e-14
    )
    assert plant_reference.steady_state_friction(STRIBECK, 10 * vs) == pytest.approx(
        6.0 + 15.0 * 10 * vs, rel=1e-12
    )
    assert plant_reference.steady_state_friction(
        STRIBECK, -vs
    ) == -plant_reference.steady_state_friction(STRIBECK, vs)


@pytest.mark.parametrize("velocity", [-0.3, -0.01, -0.002, 0.001, 0.01, 0.05, 0.5])
def test_lugre_steady_state_equals_stribeck(velocity: float) -> None:
    bristle = 0.0
    # 60 s at constant velocity: many times the slowest bristle time constant g/(σ0·|v|) = 0.8 s.
    for _ in range(60):
        bristle = friction.lugre_bristle_step(LUGRE, bristle, velocity, 1.0)
    same_levels = StribeckFriction(coulomb=6.0, static=8.0, stribeck_velocity=0.01, viscous=15.0)
    assert plant_reference.lugre_force(LUGRE, velocity, bristle) == pytest.approx(
        plant_reference.steady_state_friction(same_levels, velocity), rel=1e-9
    )


def hold_test_params(model, gravity_free: bool = True):
    """Joint 5 carries `model`, joints 6 and 7 are frictionless; optionally no gravity."""
    params = with_friction(default_plant_params(), (model, NO_FRICTION, NO_FRICTION))
    return weightless(params) if gravity_free else params


def joint5_motor_torque(joint_torque: float) -> tuple[float, float, float]:
    return (joint_torque / motor_to_joint_ratio(default_plant_params().joints[0]), 0.0, 0.0)


def run(params, command, periods: int, state=None):
    state = plant.initial_state(params) if state is None else state
    history = []
    for _ in range(periods):
        state = plant.step(state, command, DT, params)
        history.append(state)
    return history


@pytest.mark.parametrize(
    ("model", "breakaway"),
    [
        (CoulombViscousFriction(coulomb=6.0, viscous=15.0), 6.0),
        (STRIBECK, 8.0),
    ],
)
def test_joint_below_breakaway_stays_exactly_at_rest(model, breakaway: float) -> None:
    params = hold_test_params(model)
    q0 = params.q0
    history = run(params, joint5_motor_torque(0.95 * breakaway), 500)
    assert all(s.q[0] == q0[0] and s.dq[0] == 0.0 for s in history)
    # No chatter: the holding friction settles to the applied torque and never flips sign.
    assert all(s.friction[0] > 0.0 for s in history)
    assert history[-1].friction[0] == pytest.approx(0.95 * breakaway, rel=1e-9)


@pytest.mark.parametrize(
    ("model", "breakaway"),
    [
        (CoulombViscousFriction(coulomb=6.0, viscous=15.0), 6.0),
        (STRIBECK, 8.0),
    ],
)
def test_joint_above_breakaway_slides(model, breakaway: float) -> None:
    params = hold_test_params(model)
    history = run(params, joint5_motor_torque(1.05 * breakaway), 300)
    assert history[-1].dq[0] > 0.0
    assert history[-1].q[0] > params.q0[0]


def test_stribeck_friction_drops_once_sliding() -> None:
    params = hold_test_params(STRIBECK)
    history = run(params, joint5_motor_torque(9.0), 300)
    v = history[-1].dq[0]
    assert v > 5 * STRIBECK.stribeck_velocity
    assert history[-1].friction[0] == pytest.approx(
        plant_reference.steady_state_friction(STRIBECK, v), rel=1e-2
    )
    assert history[-1].friction[0] - STRIBECK.viscous * v < 6.5


def test_joints_held_by_friction_against_gravity_while_the_slide_falls() -> None:
    """Default plant, no torque: gravity on joints 5, 6 (≈2 and 5.6 N·m) is below their 6 N·m
    breakaway, on joint 7 (≈3.3 N) above its 0.5 N."""
    params = default_plant_params()
    history = run(params, (0.0, 0.0, 0.0), 300)
    assert all(s.q[:2] == params.q0[:2] and s.dq[:2] == (0.0, 0.0) for s in history)
    assert history[-1].dq[2] != 0.0


def test_lugre_below_breakaway_only_presliding() -> None:
    params = hold_test_params(LUGRE)
    applied = 0.9 * LUGRE.coulomb
    history = run(params, joint5_motor_torque(applied), 1000)
    presliding_range = LUGRE.static / LUGRE.bristle_stiffness
    displacement = max(abs(s.q[0] - params.q0[0]) for s in history)
    # Pre-sliding: the joint creeps by a few bristle ranges F_s/σ0 while the bristles load …
    assert displacement <= 3.0 * presliding_range
    # … then rests with the bristles carrying the load (σ0·z = applied), without drift.
    last = history[-1]
    assert abs(last.q[0] - history[len(history) // 2].q[0]) < 1e-3 * presliding_range
    assert abs(last.dq[0]) < 1e-6
    assert LUGRE.bristle_stiffness * last.bristle[0] == pytest.approx(applied, rel=1e-3)
    assert last.friction[0] == pytest.approx(applied, rel=1e-3)


def test_lugre_above_breakaway_slides() -> None:
    params = hold_test_params(LUGRE)
    history = run(params, joint5_motor_torque(1.2 * LUGRE.static), 500)
    assert history[-1].q[0] - params.q0[0] > 10 * LUGRE.static / LUGRE.bristle_stiffness
    assert history[-1].dq[0] > 0.0


def test_lugre_bristle_step_is_exact_at_zero_velocity() -> None:
    assert friction.lugre_bristle_step(LUGRE, 1e-4, 0.0, 1e-3) == 1e-4
    assert dataclasses.replace(LUGRE).TYPE == "lugre"
