"""The integrated plant: energy, reducer, sensors, current loop, determinism, gravity."""

import dataclasses
import math

import dh_reference
import numpy as np
import plant_reference
import pytest
import rigid_body_reference
from physics_variants import NO_FRICTION, lossless, weightless, with_friction, with_motor

from plant_emulator.params import (
    CoulombViscousFriction,
    EncoderParams,
    default_plant_params,
    motor_to_joint_ratio,
)
from plant_emulator.physics import plant, reducer, sensors

DT = 1.0e-3
ZERO = (0.0, 0.0, 0.0)


def run(params, command, periods: int, state=None, tau_ext=ZERO):
    state = plant.initial_state(params) if state is None else state
    history = [state]
    for _ in range(periods):
        state = plant.step(state, command, DT, params, tau_ext)
        history.append(state)
    return history


def free_range(params):
    """Joints 5, 6 without end stops in reach (an end stop is inelastic and takes energy)."""
    joints = tuple(
        dataclasses.replace(j, q_min=-10.0, q_max=10.0) if i < 2 else j
        for i, j in enumerate(params.joints)
    )
    return dataclasses.replace(params, joints=joints)


def moving_start(params, dq=(0.8, -0.6, 0.02), q=(0.3, 0.4, 0.1)):
    return dataclasses.replace(plant.initial_state(params, q), dq=dq)


def swing_energy(params, substeps: int):
    params = dataclasses.replace(params, substeps=substeps)
    history = run(params, ZERO, 2000, moving_start(params))
    return history, np.array([plant_reference.mechanical_energy(s, params) for s in history])


def test_energy_is_conserved_without_friction_and_damping() -> None:
    """2 s of free swinging under gravity: energy only wobbles by the integrator's O(h) error."""
    params = free_range(lossless())
    history, energy = swing_energy(params, 10)
    kinetic0 = energy[0] - dh_reference.potential_energy(history[0].q, params)
    assert max(abs(s.q[1] - history[0].q[1]) for s in history) > 0.3  # it really did swing
    assert np.ptp(energy) < 1e-2 * kinetic0
    assert abs(energy[-1] - energy[0]) < 2e-4 * kinetic0  # no secular drift
    _, finer = swing_energy(params, 20)
    assert np.ptp(finer) < 0.55 * np.ptp(energy)  # first order: halves with the step


@pytest.mark.parametrize(
    "models",
    [
        (CoulombViscousFriction(coulomb=0.0, viscous=15.0),) * 3,  # damping only
        tuple(j.friction for j in default_plant_params().joints),  # the paper's friction
    ],
)
def test_energy_is_dissipated_with_friction_on(models) -> None:
    params = free_range(with_friction(lossless(), models))
    history = run(params, ZERO, 1500, moving_start(params))
    energy = np.array([plant_reference.mechanical_energy(s, params) for s in history])
    kinetic0 = energy[0] - dh_reference.potential_energy(history[0].q, params)
    assert np.diff(energy).max() < 1e-4 * kinetic0  # never gains more than integrator noise
    assert energy[0] - energy[-1] > 0.5 * kinetic0


def test_motor_viscous_damping_dissipates() -> None:
    params = free_range(with_motor(lossless(), viscous=2e-5))
    history = run(params, ZERO, 500, moving_start(params))
    energy = [plant_reference.mechanical_energy(s, params) for s in history]
    assert energy[-1] < energy[0]


def test_reducer_maps_angle_by_ratio() -> None:
    assert reducer.motor_angle(-0.25, 100.0) == -25.0


@pytest.mark.parametrize(
    ("motor_torque", "load"),
    [(0.01, 0.0), (-0.01, -10.0)],
    ids=["driving", "back-driven"],
)
def test_reducer_losses_act_in_the_direction_power_flows(motor_torque: float, load: float) -> None:
    """Joint 5 alone, weightless, viscous only, with a lossy reducer: it settles where the
    reducer's joint torque (e·N·τ_m driving, N·τ_m/e back-driven by a load τ_ext < 0) meets
    the viscous friction and the load."""
    viscous, locked = 30.0, CoulombViscousFriction(coulomb=1e6, viscous=0.0)
    params = weightless(
        with_friction(
            lossless(), (CoulombViscousFriction(coulomb=0.0, viscous=viscous), locked, locked)
        )
    )
    joint = dataclasses.replace(
        params.joints[0], reducer=dataclasses.replace(params.joints[0].reducer, efficiency=0.8)
    )
    params = dataclasses.replace(params, joints=(joint, *params.joints[1:]))
    last = run(params, (motor_torque, 0.0, 0.0), 1000, tau_ext=(load, 0.0, 0.0))[-1]
    v = last.dq[0]
    assert v > 0.0  # driving: τ_m·q̇ > 0; back-driven: the load moves it against τ_m
    n = motor_to_joint_ratio(joint)
    torque = plant_reference.joint_torque(motor_torque, v, n, joint.reducer)
    assert torque == pytest.approx(n * motor_torque * (0.8 if load == 0.0 else 1.25))
    assert v == pytest.approx((torque - load) / viscous, rel=1e-9)


@pytest.mark.parametrize(
    ("joint_index", "viscous", "motor_torque"),
    [(0, 30.0, 0.01), (1, 30.0, -0.008), (2, 3000.0, 0.002)],
)
def test_steady_speed_and_friction_follow_the_transmission_ratio(
    joint_index: int, viscous: float, motor_torque: float
) -> None:
    """Weightless, viscous only, the other joints locked: the joint settles at N·τ_m/b and the
    drive measures N·q̇ at the motor."""
    locked = CoulombViscousFriction(coulomb=1e6, viscous=0.0)
    models = [locked, locked, locked]
    models[joint_index] = CoulombViscousFriction(coulomb=0.0, viscous=viscous)
    params = weightless(with_friction(lossless(), tuple(models)))
    command = tuple(motor_torque if i == joint_index else 0.0 for i in range(3))
    last = run(params, command, 1000)[-1]
    joint = params.joints[joint_index]
    n = motor_to_joint_ratio(joint)
    assert last.dq[joint_index] == pytest.approx(n * motor_torque / viscous, rel=1e-9)
    assert last.friction[joint_index] == pytest.approx(n * motor_torque, rel=1e-9)
    measured = plant.sense(last, params).motor_velocity[joint_index]
    resolution = 2 * math.pi / (joint.encoder.counts_per_rev * DT)
    assert measured == pytest.approx(n * last.dq[joint_index], abs=resolution)


def test_motor_to_joint_ratio_of_the_table() -> None:
    n5, n6, n7 = (motor_to_joint_ratio(j) for j in default_plant_params().joints)
    assert (n5, n6) == (350.0, 370.0)
    assert n7 == pytest.approx(132.0 * 2 * math.pi / 0.1, rel=1e-15)


def test_encoder_quantisation_matches_the_configured_resolution() -> None:
    encoder = EncoderParams(counts_per_rev=4096)
    step = 2 * math.pi / 4096
    assert [sensors.encoder_count(k * step + 1e-9, encoder) for k in range(-3, 4)] == list(
        range(-3, 4)
    )
    assert sensors.encoder_count(step * 0.999, encoder) == 0
    assert sensors.encoder_count(-step * 0.001, encoder) == -1
    assert sensors.encoder_count(2 * math.pi * 1000 + 1e-7, encoder) == 4096 * 1000


def test_sensed_counts_track_the_joint_within_one_count() -> None:
    params = weightless(lossless())
    start = plant.initial_state(params, (0.01234, -0.0211, 0.1003))  # off any count boundary
    for state in run(params, (0.01, -0.01, 0.002), 400, start)[::50]:
        counts = plant.sense(state, params).encoder_counts
        for i, joint in enumerate(params.joints):
            per_count = 2 * math.pi / (joint.encoder.counts_per_rev * motor_to_joint_ratio(joint))
            assert 0.0 <= state.q[i] - counts[i] * per_count < per_count


def test_current_loop_is_a_first_order_lag_and_saturates() -> None:
    lag = 2.0e-3
    params = weightless(with_motor(lossless(), current_time_constant=lag))
    peak = tuple(j.motor.peak_torque for j in params.joints)
    command = (0.1, -0.05, 10.0)  # joint 7 asks for 80 × its peak torque
    history = run(params, command, 10)
    for k, state in enumerate(history):
        response = 1.0 - math.exp(-k * DT / lag)
        torque = plant.sense(state, params).motor_torque
        assert torque[0] == pytest.approx(command[0] * response, rel=1e-12, abs=1e-15)
        assert torque[1] == pytest.approx(command[1] * response, rel=1e-12, abs=1e-15)
        assert torque[2] == pytest.approx(peak[2] * response, rel=1e-12, abs=1e-15)


def test_runs_repeat_bit_for_bit() -> None:
    params = default_plant_params()

    def go():
        state = plant.initial_state(params)
        for k in range(300):
            command = (0.2 * math.sin(k * 0.01), 0.1 * math.cos(k * 0.02), 0.05)
            state = plant.step(state, command, DT, params, (0.5, 0.0, 0.1))
        return state

    assert go() == go()


def test_slide_falls_freely_along_the_instrument_axis() -> None:
    """Joints 5, 6 locked by friction, joint 7 frictionless with no rotor: q7 = ½·(g·z2)·t²."""
    locked = CoulombViscousFriction(coulomb=1e6, viscous=0.0)
    params = with_friction(lossless(), (locked, locked, NO_FRICTION))
    joints = list(params.joints)
    joints[2] = dataclasses.replace(
        joints[2], motor=dataclasses.replace(joints[2].motor, rotor_inertia=0.0)
    )
    params = dataclasses.replace(params, joints=tuple(joints))
    q = (0.2, 0.5, 0.05)
    history = run(params, ZERO, 150, plant.initial_state(params, q))
    z2 = (math.cos(q[0]) * math.sin(q[1]), math.sin(q[0]) * math.sin(q[1]), math.cos(q[1]))
    along = sum(g * z for g, z in zip(params.gravity, z2, strict=True))
    t = 150 * DT
    assert history[-1].q[:2] == q[:2]
    assert history[-1].q[2] - q[2] == pytest.approx(0.5 * along * t * t, rel=1e-3)
    assert history[-1].dq[2] == pytest.approx(along * t, rel=1e-3)


def test_released_arm_swings_with_the_acceleration_of_m_inverse_g() -> None:
    params = lossless()
    q = (0.3, 0.6, 0.1)
    first = run(params, ZERO, 1, plant.initial_state(params, q))[-1]
    inertia = np.array(rigid_body_reference.inertia_matrix(q, params)) + np.diag(
        [motor_to_joint_ratio(j) ** 2 * j.motor.rotor_inertia for j in params.joints]
    )
    expected = np.linalg.solve(inertia, -np.array(rigid_body_reference.gravity_vector(q, params)))
    assert np.array(first.dq) / DT == pytest.approx(expected, rel=1e-2)


def test_external_load_with_the_paper_sign_cancels_equal_drive_torque() -> None:
    params = weightless(with_motor(lossless(), current_time_constant=0.0))
    command = (0.01, 0.01, 0.001)
    load = tuple(motor_to_joint_ratio(j) * c for j, c in zip(params.joints, command, strict=True))
    last = run(params, command, 200, tau_ext=load)[-1]
    assert last.dq == pytest.approx(ZERO, abs=1e-12)


def test_end_stop_holds_the_joint_at_its_limit() -> None:
    params = weightless(lossless())
    peak = params.joints[2].motor.peak_torque
    history = run(params, (0.0, 0.0, peak), 1500)
    assert max(s.q[2] for s in history) == params.joints[2].q_max
    assert history[-1].q[2] == params.joints[2].q_max
    assert history[-1].dq[2] == 0.0


def test_truth_reports_state_and_forces() -> None:
    params = default_plant_params()
    state = run(params, (0.05, 0.0, 0.0), 20)[-1]
    truth = plant.truth(state)
    assert (truth.t, truth.q, truth.dq, truth.friction, truth.motor_torque) == (
        state.t,
        state.q,
        state.dq,
        state.friction,
        state.motor_torque,
    )
    assert truth.t == pytest.approx(20 * DT)


def test_compliant_reducer_is_refused_until_modelled() -> None:
    params = default_plant_params()
    joint = dataclasses.replace(
        params.joints[0], reducer=dataclasses.replace(params.joints[0].reducer, stiffness=1e4)
    )
    with pytest.raises(ValueError, match="compliant"):
        plant.initial_state(dataclasses.replace(params, joints=(joint, *params.joints[1:])))


def test_a_closed_brake_holds_joint_6_against_gravity_and_stops_it_moving():
    # At q6 = 0.3 rad gravity (7.7 N·m) exceeds joint 6's static friction (6 N·m): free, it
    # sinks; braked (148 N·m at the joint), it holds exactly, and a moving joint is stopped.
    params = dataclasses.replace(default_plant_params(), q0=(0.0, 0.3, 0.1))
    assert abs(rigid_body_reference.gravity_vector(params.q0, params)[1]) > 6.0
    braked = (False, True, False)
    state = plant.initial_state(params)
    free, held = state, state
    for _ in range(200):
        free = plant.step(free, ZERO, DT, params)
        held = plant.step(held, ZERO, DT, params, brakes=braked)
    assert abs(free.q[1] - 0.3) > 1e-2
    assert held.q[1] == 0.3 and held.dq[1] == 0.0
    moving = dataclasses.replace(state, dq=(0.0, 0.5, 0.0))  # rad/s, the trajectory's peak
    history = [moving]
    for _ in range(10):
        history.append(plant.step(history[-1], ZERO, DT, params, brakes=braked))
    assert history[5].dq[1] == 0.0  # at rest within 5 ms
    assert max(abs(s.q[1] - 0.3) for s in history) < 1e-3  # rad
    assert history[-1].q[1] == history[5].q[1]


def test_a_brake_of_no_holding_torque_changes_nothing_to_the_bit():
    base = default_plant_params()
    joints = tuple(
        dataclasses.replace(j, motor=dataclasses.replace(j.motor, brake_holding_torque=0.0))
        for j in base.joints
    )
    params = dataclasses.replace(base, joints=joints)
    state = plant.initial_state(params)
    command = (0.1, -0.05, 0.02)
    for _ in range(5):
        free = plant.step(state, command, DT, params)
        state = plant.step(state, command, DT, params, brakes=(True, True, True))
        assert state == free
