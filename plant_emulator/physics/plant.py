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

A closed holding brake is a clamp on its motor: it adds N·(brake holding torque) to the joint's
dry friction level, resolved exactly like friction, so a braked joint whose load stays below
that holds exactly still (and a moving one is stopped within a few sub-steps). Its force shows
in the joint's friction.
"""

from dataclasses import dataclass

from plant_emulator.params import PlantParams, Vec3, motor_to_joint_ratio
from plant_emulator.physics import friction, motor, reducer, sensors
from plant_emulator.physics.dry_friction import solve_velocity
from plant_emulator.physics.rigid_body import dynamics_terms_flat
from plant_emulator.physics.sensors import Sensors
from plant_emulator.physics.substep_constants import substep_constants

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
    joints = params.joints
    return (
        sensors.encoder_count(reducer.motor_angle(q[0], ratios[0]), joints[0].encoder),
        sensors.encoder_count(reducer.motor_angle(q[1], ratios[1]), joints[1].encoder),
        sensors.encoder_count(reducer.motor_angle(q[2], ratios[2]), joints[2].encoder),
    )


def initial_state(params: PlantParams, q0: Vec3 | None = None) -> PlantState:
    """The plant at rest at q0 (default params.q0) at t = 0, with no torque applied."""
    _check_supported(params)
    q = params.q0 if q0 is None else q0
    for index, joint in enumerate(params.joints):
        if not joint.q_min <= q[index] <= joint.q_max:
            raise ValueError(f"q0[{index}] = {q[index]} lies outside the end stops")
    return PlantState(
        t=0.0,
        q=q,
        dq=ZERO,
        motor_torque=ZERO,
        bristle=ZERO,
        friction=ZERO,
        encoder_counts=_encoder_counts(q, params, _ratios(params)),
        measured_motor_velocity=ZERO,
    )


NO_BRAKES = (False, False, False)


def step(
    state: PlantState,
    motor_torque_cmd: Vec3,
    dt: float,
    params: PlantParams,
    tau_ext: Vec3 = ZERO,
    brakes: tuple[bool, bool, bool] = NO_BRAKES,
) -> PlantState:
    """Advance the plant by one control period dt (s) under a constant torque set-point.

    motor_torque_cmd: the drive's current-loop set-point, motor N·m (saturated here at the motor's
    peak torque). tau_ext: external joint-side load, N·m, N·m, N, with the sign of eq. (1).
    brakes: which joints' holding brakes are closed over the period.
    """
    if not dt > 0.0:
        raise ValueError(f"dt must be positive, got {dt}")
    # The sub-step loop below runs at ≥ 10 kHz: it works on local scalars, one name per joint
    # (suffix 5, 6, 7), reads constants precomputed per parameter set and period, and builds
    # no matrix, tuple of joints or dataclass per sub-step. The current loop (see
    # motor.CurrentLoopStep), the reducer's torque map (reducer.py) and the end stops are written
    # out; only the speed-dependent Stribeck and LuGre friction call into friction.py.
    constants = substep_constants(params, dt)
    h = constants.h
    rb = constants.rigid_body
    j5, j6, j7 = constants.joints
    joints = params.joints
    target5 = motor.saturate(motor_torque_cmd[0], joints[0].motor)
    target6 = motor.saturate(motor_torque_cmd[1], joints[1].motor)
    target7 = motor.saturate(motor_torque_cmd[2], joints[2].motor)
    loop5, loop6, loop7 = j5.current_loop, j6.current_loop, j7.current_loop
    ext5, ext6, ext7 = tau_ext
    n5, n6, n7 = j5.ratio, j6.ratio, j7.ratio
    rotor5, rotor6, rotor7 = j5.rotor_inertia, j6.rotor_inertia, j7.rotor_inertia
    diag5, diag6, diag7 = j5.diagonal, j6.diagonal, j7.diagonal
    clamp5 = j5.brake_level if brakes[0] else 0.0
    clamp6 = j6.brake_level if brakes[1] else 0.0
    clamp7 = j7.brake_level if brakes[2] else 0.0
    dry5, dry6, dry7 = j5.dry_level + clamp5, j6.dry_level + clamp6, j7.dry_level + clamp7
    lugre5, lugre6, lugre7 = j5.lugre, j6.lugre, j7.lugre

    q5, q6, q7 = state.q
    v5, v6, v7 = state.dq
    torque5, torque6, torque7 = state.motor_torque
    z5, z6, z7 = state.bristle
    friction5, friction6, friction7 = state.friction
    for _ in range(constants.substeps):
        # Current loop: the mean torque over the sub-step drives the mechanics.
        if loop5.ideal:
            mean5 = torque5 = target5
        else:
            error = torque5 - target5
            torque5 = target5 + error * loop5.decay
            mean5 = target5 + error * loop5.decay_complement / loop5.ratio
        if loop6.ideal:
            mean6 = torque6 = target6
        else:
            error = torque6 - target6
            torque6 = target6 + error * loop6.decay
            mean6 = target6 + error * loop6.decay_complement / loop6.ratio
        if loop7.ideal:
            mean7 = torque7 = target7
        else:
            error = torque7 - target7
            torque7 = target7 + error * loop7.decay
            mean7 = target7 + error * loop7.decay_complement / loop7.ratio

        # Reducer: losses act in the direction power flows.
        drive5 = n5 * mean5
        if j5.efficiency != 1.0:
            drive5 = drive5 / j5.efficiency if mean5 * v5 < 0.0 else drive5 * j5.efficiency
        drive6 = n6 * mean6
        if j6.efficiency != 1.0:
            drive6 = drive6 / j6.efficiency if mean6 * v6 < 0.0 else drive6 * j6.efficiency
        drive7 = n7 * mean7
        if j7.efficiency != 1.0:
            drive7 = drive7 / j7.efficiency if mean7 * v7 < 0.0 else drive7 * j7.efficiency

        h00, h01, h02, h11, h12, h22, bias5, bias6, bias7 = dynamics_terms_flat(
            rb, q5, q6, q7, v5, v6, v7
        )
        explicit5 = 0.0 if lugre5 is None else friction.lugre_bristle_explicit(lugre5, v5, z5)
        explicit6 = 0.0 if lugre6 is None else friction.lugre_bristle_explicit(lugre6, v6, z6)
        explicit7 = 0.0 if lugre7 is None else friction.lugre_bristle_explicit(lugre7, v7, z7)
        if j5.stribeck is not None:
            dry5 = friction.dry_level(j5.stribeck, abs(v5)) + clamp5
        if j6.stribeck is not None:
            dry6 = friction.dry_level(j6.stribeck, abs(v6)) + clamp6
        if j7.stribeck is not None:
            dry7 = friction.dry_level(j7.stribeck, abs(v7)) + clamp7

        # A·v⁺ = b − h·f_dry with A = H + diag(N²J_m + h·damping), b the momentum (H + N²J_m)·v
        # plus h times the explicit forces.
        new5, new6, new7, dry_force5, dry_force6, dry_force7 = solve_velocity(
            h00 + diag5,
            h01,
            h02,
            h11 + diag6,
            h12,
            h22 + diag7,
            (h00 * v5 + h01 * v6 + h02 * v7)
            + rotor5 * v5
            + h * (drive5 - bias5 - ext5 - explicit5),
            (h01 * v5 + h11 * v6 + h12 * v7)
            + rotor6 * v6
            + h * (drive6 - bias6 - ext6 - explicit6),
            (h02 * v5 + h12 * v6 + h22 * v7)
            + rotor7 * v7
            + h * (drive7 - bias7 - ext7 - explicit7),
            dry5,
            dry6,
            dry7,
            h,
            v5,
            v6,
            v7,
        )
        friction5 = explicit5 + j5.friction_damping * new5 + dry_force5
        friction6 = explicit6 + j6.friction_damping * new6 + dry_force6
        friction7 = explicit7 + j7.friction_damping * new7 + dry_force7
        z5 = 0.0 if lugre5 is None else friction.lugre_bristle_step(lugre5, z5, new5, h)
        z6 = 0.0 if lugre6 is None else friction.lugre_bristle_step(lugre6, z6, new6, h)
        z7 = 0.0 if lugre7 is None else friction.lugre_bristle_step(lugre7, z7, new7, h)

        # Semi-implicit position update; the end stops are inelastic: clamp the position and
        # remove the velocity into the stop.
        q5 += h * new5
        if q5 < j5.q_min:
            q5, v5 = j5.q_min, max(new5, 0.0)
        elif q5 > j5.q_max:
            q5, v5 = j5.q_max, min(new5, 0.0)
        else:
            v5 = new5
        q6 += h * new6
        if q6 < j6.q_min:
            q6, v6 = j6.q_min, max(new6, 0.0)
        elif q6 > j6.q_max:
            q6, v6 = j6.q_max, min(new6, 0.0)
        else:
            v6 = new6
        q7 += h * new7
        if q7 < j7.q_min:
            q7, v7 = j7.q_min, max(new7, 0.0)
        elif q7 > j7.q_max:
            q7, v7 = j7.q_max, min(new7, 0.0)
        else:
            v7 = new7

    q = (q5, q6, q7)
    counts = _encoder_counts(q, params, (n5, n6, n7))
    before, estimate = state.encoder_counts, state.measured_motor_velocity
    lag = params.velocity_filter_time_constant
    velocity = (
        sensors.measured_velocity(estimate[0], counts[0], before[0], joints[0].encoder, dt, lag),
        sensors.measured_velocity(estimate[1], counts[1], before[1], joints[1].encoder, dt, lag),
        sensors.measured_velocity(estimate[2], counts[2], before[2], joints[2].encoder, dt, lag),
    )
    return PlantState(
        t=state.t + dt,
        q=q,
        dq=(v5, v6, v7),
        motor_torque=(torque5, torque6, torque7),
        bristle=(z5, z6, z7),
        friction=(friction5, friction6, friction7),
        encoder_counts=counts,
        measured_motor_velocity=velocity,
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
    return Truth(
        t=state.t, q=state.q, dq=state.dq, friction=state.friction, motor_torque=state.motor_torque
    )
