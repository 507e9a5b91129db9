"""The emulated RCM plant: state, one control period of integration, and its sensors.

Equation of motion (paper eq. 1, docs/rcm_model.md), joint side:

    (H(q) + diag(N²J_m))·q̈ + C(q, q̇)·q̇ + diag(N²B_m)·q̇ + G(q) + F(q̇) + τ_ext = τ_j,

with τ_j the reducer's output for the current-loop motor torque. τ_ext enters with the paper's
sign: a positive τ_ext is a load opposing positive joint torque.

Integration: `params.substeps` fixed sub-steps per control period, each a semi-implicit Euler
step (velocity first, then position with the new velocity) in which viscous terms are implicit
and dry friction is resolved exactly (dry_friction.py); the current-loop lag and the LuGre
bristles are advanced with their exact exponentials. Fixed steps and a fixed operation order make
a run bit-for-bit repeatable. The mechanical end stops are inelastic: a joint reaching q_min or
q_max stops there.
"""

from dataclasses import dataclass

from plant_emulator.params import (
    JointParams,
    LuGreFriction,
    PlantParams,
    Vec3,
    motor_to_joint_ratio,
)
from plant_emulator.physics import friction, motor, reducer, rigid_body, sensors
from plant_emulator.physics.dry_friction import solve_velocity
from plant_emulator.physics.sensors import Sensors

ZERO: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True, slots=True)
class PlantState:
    """Everything the plant remembers between control periods."""

    t: float
    """Plant time, s."""
    q: Vec3
    """Joint position, rad, rad, m."""
    dq: Vec3
    """Joint velocity, rad/s, rad/s, m/s."""
    motor_torque: Vec3
    """Current-loop output (torque actual), motor N·m."""
    bristle: Vec3
    """LuGre bristle deflection, rad, rad, m (0 for joints without LuGre friction)."""
    friction: Vec3
    """Joint friction F acting over the last sub-step, N·m, N·m, N (positive opposes q̇ > 0)."""
    encoder_counts: tuple[int, int, int]
    """Motor encoder counts at t."""
    measured_motor_velocity: Vec3
    """The drive's velocity estimate at t, motor rad/s."""


@dataclass(frozen=True, slots=True)
class Truth:
    """The plant's true state for telemetry (not visible to the controller)."""

    t: float
    """Plant time, s."""
    q: Vec3
    """Joint position, rad, rad, m."""
    dq: Vec3
    """Joint velocity, rad/s, rad/s, m/s."""
    friction: Vec3
    """Joint friction, N·m, N·m, N (positive opposes q̇ > 0)."""
    motor_torque: Vec3
    """Current-loop output, motor N·m."""


def _ratios(params: PlantParams) -> Vec3:
    n5, n6, n7 = (motor_to_joint_ratio(joint) for joint in params.joints)
    return (n5, n6, n7)


def _check_supported(params: PlantParams) -> None:
    for index, joint in enumerate(params.joints):
        if joint.reducer.stiffness != 0.0:
            raise ValueError(
                f"joint {index + 5}: a compliant reducer (stiffness > 0) is not modelled yet"
            )


def _encoder_counts(q: Vec3, params: PlantParams, ratios: Vec3) -> tuple[int, int, int]:
    c5, c6, c7 = (
        sensors.encoder_count(reducer.motor_angle(q[i], ratios[i]), params.joints[i].encoder)
        for i in range(3)
    )
    return (c5, c6, c7)


def initial_state(params: PlantParams, q0: Vec3 | None = None) -> PlantState:
    """The plant at rest at q0 (default params.q0) at t = 0, with no torque applied."""
    _check_supported(params)
    q = params.q0 if q0 is None else q0
    for index, joint in enumerate(params.joints):
        if not joint.q_min <= q[index] <= joint.q_max:
            raise ValueError(f"q0[{index}] = {q[index]} lies outside the end stops")
    return PlantState(
        t=0.0, q=q, dq=ZERO, motor_torque=ZERO, bristle=ZERO, friction=ZERO,
        encoder_counts=_encoder_counts(q, params, _ratios(params)),
        measured_motor_velocity=ZERO,
    )


def _end_stop(q: float, v: float, joint: JointParams) -> tuple[float, float]:
    """Inelastic mechanical stop: clamp the position and remove velocity into the stop."""
    if q < joint.q_min:
        return joint.q_min, max(v, 0.0)
    if q > joint.q_max:
        return joint.q_max, min(v, 0.0)
    return q, v


def step(state: PlantState, motor_torque_cmd: Vec3, dt: float, params: PlantParams,
         tau_ext: Vec3 = ZERO) -> PlantState:
    """Advance the plant by one control period dt (s) under a constant torque set-point.

    motor_torque_cmd: the drive's current-loop set-point, motor N·m (saturated here at the motor's
    peak torque). tau_ext: external joint-side load, N·m, N·m, N, with the sign of eq. (1).
    """
    if not dt > 0.0:
        raise ValueError(f"dt must be positive, got {dt}")
    joints = params.joints
    ratios = _ratios(params)
    h = dt / params.substeps
    targets = tuple(motor.saturate(motor_torque_cmd[i], joints[i].motor) for i in range(3))
    rotor_inertia = tuple(ratios[i] ** 2 * joints[i].motor.rotor_inertia for i in range(3))
    damping = tuple(
        ratios[i] ** 2 * joints[i].motor.viscous + friction.implicit_damping(joints[i].friction)
        for i in range(3)
    )
    lugre = tuple(
        joint.friction if isinstance(joint.friction, LuGreFriction) else None
        for joint in joints
    )

    q, v, torque, bristle, applied_friction = (
        state.q, state.dq, state.motor_torque, state.bristle, state.friction
    )
    for _ in range(params.substeps):
        loop = tuple(
            motor.current_loop_step(torque[i], targets[i], joints[i].motor, h) for i in range(3)
        )
        drive = tuple(
            reducer.joint_torque(loop[i][1], v[i], ratios[i], joints[i].reducer) for i in range(3)
        )
        inertia, bias = rigid_body.dynamics_terms(q, v, params)
        explicit = tuple(
            0.0 if lugre[i] is None else friction.lugre_bristle_explicit(lugre[i], v[i], bristle[i])
            for i in range(3)
        )
        a = tuple(
            tuple(
                inertia[i][j] + ((rotor_inertia[i] + h * damping[i]) if i == j else 0.0)
                for j in range(3)
            )
            for i in range(3)
        )
        b = tuple(
            (inertia[i][0] * v[0] + inertia[i][1] * v[1] + inertia[i][2] * v[2])
            + rotor_inertia[i] * v[i]
            + h * (drive[i] - bias[i] - tau_ext[i] - explicit[i])
            for i in range(3)
        )
        dry = tuple(friction.dry_level(joints[i].friction, abs(v[i])) for i in range(3))
        v_new, dry_force = solve_velocity(a, b, dry, h, v)
        stopped = tuple(
            _end_stop(q[i] + h * v_new[i], v_new[i], joints[i]) for i in range(3)
        )
        applied_friction = tuple(
            explicit[i] + friction.implicit_damping(joints[i].friction) * v_new[i] + dry_force[i]
            for i in range(3)
        )
        bristle = tuple(
            0.0 if lugre[i] is None
            else friction.lugre_bristle_step(lugre[i], bristle[i], v_new[i], h)
            for i in range(3)
        )
        q = (stopped[0][0], stopped[1][0], stopped[2][0])
        v = (stopped[0][1], stopped[1][1], stopped[2][1])
        torque = (loop[0][0], loop[1][0], loop[2][0])

    counts = _encoder_counts(q, params, ratios)
    velocity = tuple(
        sensors.measured_velocity(
            state.measured_motor_velocity[i], counts[i], state.encoder_counts[i],
            joints[i].encoder, dt, params.velocity_filter_time_constant,
        )
        for i in range(3)
    )
    return PlantState(
        t=state.t + dt, q=q, dq=v, motor_torque=torque, bristle=bristle,
        friction=applied_friction, encoder_counts=counts, measured_motor_velocity=velocity,
    )


def sense(state: PlantState, params: PlantParams) -> Sensors:
    """The drives' measurements at state.t: encoder counts, velocity estimate, torque actual."""
    del params  # the measurements are computed as the state advances; kept for the API
    return Sensors(
        encoder_counts=state.encoder_counts,
        motor_velocity=state.measured_motor_velocity,
        motor_torque=state.motor_torque,
    )


def truth(state: PlantState) -> Truth:
    """The true joint state and forces for telemetry."""
    return Truth(t=state.t, q=state.q, dq=state.dq, friction=state.friction,
                 motor_torque=state.motor_torque)


def mechanical_energy(state: PlantState, params: PlantParams) -> float:
    """Kinetic energy of links and rotors plus gravitational potential, J."""
    ratios = _ratios(params)
    rotors = sum(
        0.5 * ratios[i] ** 2 * params.joints[i].motor.rotor_inertia * state.dq[i] ** 2
        for i in range(3)
    )
    return (rigid_body.kinetic_energy(state.q, state.dq, params) + rotors
            + rigid_body.potential_energy(state.q, params))

