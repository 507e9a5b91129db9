"""The paper's motion envelope (§I) and the check every trajectory passes before a run."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from bench_common.config_fields import field_doc
from rcm_hil.joint_values import Vec3
from rcm_hil.model.kinematics import REVOLUTE
from rcm_hil.trajectories.base import Trajectory

JOINT_NAMES = (5, 6, 7)


@dataclass(frozen=True, slots=True)
class EnvelopeLimits:
    """RCM motion limits: below 3 Hz, rotary below π/3 rad/s, translational below 30 mm/s."""

    max_frequency_hz: float = field(
        default=3.0, metadata=field_doc("highest frequency of the motion, Hz", 0.0)
    )
    max_rotary_speed: float = field(
        default=math.pi / 3.0, metadata=field_doc("speed limit of joints 5, 6, rad/s", 0.0)
    )
    max_translational_speed: float = field(
        default=0.03, metadata=field_doc("speed limit of joint 7, m/s", 0.0)
    )
    check_step: float = field(
        default=1e-3, metadata=field_doc("sampling step of the speed check, s", 1e-6)
    )


class TrajectoryEnvelopeError(ValueError):
    """A trajectory leaves the envelope; names the joint, time, value and limit."""

    def __init__(
        self, joint: int, quantity: str, time: float, value: float, limit: float, unit: str
    ) -> None:
        self.joint, self.quantity, self.time = joint, quantity, time
        self.value, self.limit, self.unit = value, limit, unit
        super().__init__(
            f"joint {joint}: {quantity} {value:.6g} {unit} exceeds the limit {limit:.6g} {unit} "
            f"at t = {time:.4f} s"
        )

    def __reduce__(self) -> tuple[type, tuple[int, str, float, float, float, str]]:
        # by its arguments, so that it comes back whole from a worker process (a campaign's)
        return type(self), (self.joint, self.quantity, self.time, self.value, self.limit, self.unit)


def check_envelope(
    trajectory: Trajectory,
    duration: float,
    limits: EnvelopeLimits,
    position_range: tuple[Vec3, Vec3] | None = None,
) -> None:
    """Raise `TrajectoryEnvelopeError` at the first violation over [0, duration] (s).

    Frequencies come from the trajectory where it knows them; speeds, and positions against
    `position_range` ((lowest, highest) per joint, rad, rad, m: the safety limits, beyond which
    the bench stops a joint) where given, are sampled every `limits.check_step`, end point
    included.
    """
    for index, f in enumerate(trajectory.max_frequency_hz()):
        if f is not None and f > limits.max_frequency_hz:
            raise TrajectoryEnvelopeError(
                JOINT_NAMES[index], "frequency", 0.0, f, limits.max_frequency_hz, "Hz"
            )
    steps = math.ceil(duration / limits.check_step)
    for k in range(steps + 1):
        t = min(k * limits.check_step, duration)
        setpoint = trajectory.sample(t)
        dq = setpoint.dq
        if position_range is not None:
            _check_position(setpoint.q, position_range, t)
        for index in range(3):
            if REVOLUTE[index]:
                limit, unit, what = limits.max_rotary_speed, "rad/s", "rotary speed"
            else:
                limit, unit, what = limits.max_translational_speed, "m/s", "translational speed"
            if abs(dq[index]) > limit:
                raise TrajectoryEnvelopeError(
                    JOINT_NAMES[index], what, t, abs(dq[index]), limit, unit
                )


def _check_position(q: Vec3, position_range: tuple[Vec3, Vec3], t: float) -> None:
    lowest, highest = position_range
    for index in range(3):
        unit = "rad" if REVOLUTE[index] else "m"
        for bound, beyond in (
            (highest[index], q[index] > highest[index]),
            (lowest[index], q[index] < lowest[index]),
        ):
            if beyond:
                raise TrajectoryEnvelopeError(
                    JOINT_NAMES[index], "position", t, q[index], bound, unit
                )
