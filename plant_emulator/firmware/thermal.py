"""The drive's thermal protection: the motor's load as an I²t estimate of its heating.

A first-order model in units of the rated load: with i the torque actual over the motor's
rated torque 0x6076 (current over rated current), the load x follows dx/dt = (i² − x) / τ, so
that the rated torque held forever brings x to 1, and twice the rated torque to 4, crossing 1
after τ · ln(4/3) ≈ 0.29 τ. Past the limit the winding is too hot: the drive faults with EMCY
0x4210 (over-temperature), as a drive's I²t or winding-temperature protection does.
"""

import math


class ThermalModel:
    """The thermal load of one motor, 1 = what its rated torque gives when held forever."""

    def __init__(self, time_constant_s: float, limit: float) -> None:
        if not time_constant_s > 0.0 or not limit > 0.0:
            raise ValueError(
                f"thermal time constant {time_constant_s} s and limit {limit} must be above 0"
            )
        self.time_constant_s = time_constant_s
        self.limit = limit
        self.load = 0.0  # a motor at ambient temperature

    def step(self, torque_per_rated: float, dt: float) -> bool:
        """Heat for dt s at a torque of ``torque_per_rated`` × the rated one (exact for a
        torque held over dt); whether the load is now past the limit."""
        if dt > 0.0:
            heat = torque_per_rated * torque_per_rated
            self.load = heat + (self.load - heat) * math.exp(-dt / self.time_constant_s)
        return self.load > self.limit
