"""Rigid harmonic reducer (and lead screw for joint 7): maps torque and speed by N.

N is `motor_to_joint_ratio` (η for joints 5, 6; η·2π/lead for joint 7). Motor-side units are
N·m and rad/s; joint-side N·m and rad/s (joints 5, 6) or N and m/s (joint 7).

Efficiency e applies in the direction power flows: driving the load, the output is e·N·τ_m;
back-driven (the load pushes the motor), the motor's torque appears at the output as N·τ_m/e,
since the meshing losses now help the motor hold. Either way the reducer never creates energy.
"""

from plant_emulator.params import ReducerParams


def joint_torque(
    motor_torque: float, joint_velocity: float, ratio: float, reducer: ReducerParams
) -> float:
    """Joint-side torque (N·m or N) produced by a motor torque (N·m) at a joint velocity."""
    ideal = ratio * motor_torque
    if reducer.efficiency == 1.0:
        return ideal
    if motor_torque * joint_velocity < 0.0:
        return ideal / reducer.efficiency
    return ideal * reducer.efficiency


def motor_velocity(joint_velocity: float, ratio: float) -> float:
    """Motor speed, rad/s, for a joint speed (rad/s or m/s)."""
    return ratio * joint_velocity


def motor_angle(joint_position: float, ratio: float) -> float:
    """Motor angle, rad, for a joint position (rad or m); both zero together."""
    return ratio * joint_position
