"""The drive's current loop seen from the mechanics: saturation and a first-order lag.

The loop realises the motor torque k_t·i; with a PI current controller tuned for its bandwidth,
torque follows the set-point as a first-order lag of time constant T_c. The lag is solved
exactly over each sub-step, so any T_c ≥ 0 is stable at any step. Units: N·m (motor side), s.
"""

import math
from dataclasses import dataclass

from plant_emulator.params import MotorParams


def saturate(torque_cmd: float, motor: MotorParams) -> float:
    """Clamp a torque set-point to ± the motor's peak torque, N·m."""
    return max(-motor.peak_torque, min(motor.peak_torque, torque_cmd))


@dataclass(frozen=True, slots=True)
class CurrentLoopStep:
    """The lag's exact solution over one sub-step of h seconds, toward a constant target.

    With error = torque − target at the start of the interval:

        torque at the end  = target + error·decay,
        mean torque over h = target + error·decay_complement / ratio,

    the mean being the exact impulse divided by h, which the integrator applies to the
    mechanics. An ideal loop (T_c = 0) reaches the target at once: both equal the target.
    """

    ideal: bool
    """T_c = 0: the torque equals its target."""
    decay: float
    """exp(−h/T_c), 1 (0 when ideal)."""
    decay_complement: float
    """1 − decay, 1."""
    ratio: float
    """h/T_c, 1 (0 when ideal)."""


def current_loop_step(motor: MotorParams, h: float) -> CurrentLoopStep:
    """The coefficients of one sub-step of h seconds (s) of the motor's current loop."""
    if motor.current_time_constant == 0.0:
        return CurrentLoopStep(ideal=True, decay=0.0, decay_complement=1.0, ratio=0.0)
    ratio = h / motor.current_time_constant
    decay = math.exp(-ratio)
    return CurrentLoopStep(ideal=False, decay=decay, decay_complement=1.0 - decay, ratio=ratio)
