"""The interface of a joint-space reference trajectory."""

from __future__ import annotations

from typing import Protocol

from rcm_hil.joint_values import Setpoint


class Trajectory(Protocol):
    """A reference q_d(t), q̇_d(t), q̈_d(t), SI units, joint order 5, 6, 7."""

    def sample(self, t: float) -> Setpoint:
        """The set point at time t (s)."""
        ...

    def max_frequency_hz(self) -> tuple[float | None, float | None, float | None]:
        """Highest frequency per joint (Hz); None where the trajectory has no periodic content
        known in closed form (point-to-point, sampled data)."""
        ...
