"""Rigid harmonic reducer (and lead screw for joint 7): maps torque and speed by N.

N is `motor_to_joint_ratio` (η for joints 5, 6; η·2π/lead for joint 7). Motor-side units are
N·m and rad/s; joint-side N·m and rad/s (joints 5, 6) or N and m/s (joint 7).

Efficiency e applies in the direction power flows: driving the load, the output is e·N·τ_m;
back-driven (the load pushes the motor), the motor's torque appears at the output as N·τ_m/e,
since the meshing losses now help the motor hold. Either way the reducer never creates energy.
That torque map runs at the sub-step rate and is written out in plant.step's loop.
"""


def motor_angle(joint_position: float, ratio: float) -> float:
    """Motor angle, rad, for a joint position (rad or m); both zero together."""
    return ratio * joint_position
