"""The approach move: from where the joints are to a trajectory's first set point before tracking.

First the path holds where the joints are while the controller's output is weighed in from 0
to 1 (the gain ramp: no torque step at enable, and as the path does not move the joints need
not catch up with it afterwards, which would take them past the approach's limits); then one
quintic per joint (`QuinticSegment`) from rest there to the trajectory's q(0), q̇(0), q̈(0), so
tracking begins without a step in position, velocity or acceleration (a ramp-in when the
trajectory starts moving). The quintic's duration is the shortest whole number of control
periods in which every joint keeps within its approach speed and acceleration; the same for
all joints, so they arrive together.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from bench_common.config_fields import field_doc
from rcm_hil.joint_values import Setpoint, Vec3
from rcm_hil.model.linalg import as_vec3
from rcm_hil.trajectories.quintic import QuinticSegment

_SAMPLES = 200  # points per segment at which the speed and acceleration limits are checked
# The path is planned to this fraction of the limits: the quintic's true extremes lie between
# two samples (a hair above them), and the joints follow the path with a small error, so that
# the measured speed stays within the limit too.
_MARGIN = 0.95
# The path's acceleration is planned to this fraction of its limit: a joint held by static
# friction lags the path, breaks away and catches up faster than the path accelerates (with
# FSMCC 1.6 rad/s² above a path planned to 95 %), and its measured acceleration is what must
# stay within the limit.
_ACCELERATION_MARGIN = 0.6
_LONGEST_S = 60.0  # an approach that would take longer is refused (limits far too tight)


@dataclass(frozen=True, slots=True)
class ApproachLimits:
    """How the joints move to the trajectory's first point before tracking starts.

    The joint order is 5, 6, 7; joints 5, 6 in rad, rad/s, rad/s², joint 7 in m, m/s, m/s².
    (Until drive profiles carry them, per joint here.)"""

    max_speed: tuple[float, ...] = field(
        default=(0.8, 0.8, 0.03),
        metadata=field_doc(
            "approach speed limit per joint: rad/s (5, 6), m/s (7); at least the "
            "trajectory's initial speed, which the approach ends with"
        ),
    )
    max_acceleration: tuple[float, ...] = field(
        default=(5.0, 5.0, 0.5),
        metadata=field_doc("approach acceleration limit per joint: rad/s² (5, 6), m/s² (7)"),
    )
    tolerance: tuple[float, ...] = field(
        default=(1e-3, 1e-3, 1e-4),
        metadata=field_doc(
            "no approach when every joint is this close to the trajectory's first point: "
            "rad (5, 6), m (7)"
        ),
    )
    gain_ramp: float = field(
        default=0.05,
        metadata=field_doc(
            "the controller's output is blended in from 0 to 1 over this long at the start "
            "of the approach, the path holding still meanwhile, s",
            0.0,
        ),
    )

    def __post_init__(self) -> None:
        for name in ("max_speed", "max_acceleration", "tolerance"):
            values = as_vec3(name, getattr(self, name))
            if not all(v > 0.0 for v in values):
                raise ValueError(f"{name} {list(values)}: every value must be positive")


class ApproachError(ValueError):
    """No approach within the limits: names the joint, the quantity and the limit."""


def needs_approach(q: Vec3, first: Setpoint, limits: ApproachLimits) -> bool:
    """Whether joints at `q` (rad, rad, m) are farther from `first.q` than the tolerance."""
    return any(abs(q[j] - first.q[j]) > limits.tolerance[j] for j in range(3))


def check_reachable(first: Setpoint, limits: ApproachLimits) -> None:
    """Raise `ApproachError` when the approach cannot end on `first` within the limits: its
    velocity or acceleration beyond them (checked before a run starts)."""
    for j, (name, unit) in enumerate((("5", "rad/s"), ("6", "rad/s"), ("7", "m/s"))):
        if abs(first.dq[j]) >= _MARGIN * limits.max_speed[j]:
            raise ApproachError(
                f"joint {name}: the trajectory starts at {abs(first.dq[j]):.4g} {unit}, not "
                f"below the approach speed limit max_speed {limits.max_speed[j]:g} {unit} "
                f"(with a 5 % margin): the approach must end at that speed"
            )
        if abs(first.ddq[j]) >= _ACCELERATION_MARGIN * limits.max_acceleration[j]:
            raise ApproachError(
                f"joint {name}: the trajectory starts at {abs(first.ddq[j]):.4g} {unit}/s, not "
                f"below max_acceleration {limits.max_acceleration[j]:g} {unit}/s (with a "
                f"{1 - _ACCELERATION_MARGIN:.0%} margin)"
            )


class Approach:
    """The planned move: `sample(τ)` for τ (s) from 0 to `duration`, `cycles` periods long:
    the gain ramp (`ramp` s, the path holding still), then the quintics."""

    __slots__ = ("cycles", "duration", "ramp", "segments")

    def __init__(self, segments: tuple[QuinticSegment, ...], cycles: int, ramp: float) -> None:
        self.segments = segments
        self.cycles = cycles
        self.ramp = ramp
        self.duration = ramp + segments[0].duration

    def sample(self, tau: float) -> Setpoint:
        """The approach's set point at τ (s after it began)."""
        moving = tau - self.ramp  # the segments clamp a time before their start to it
        q, dq, ddq = zip(*(s.at(moving) for s in self.segments), strict=True)
        return Setpoint(q, dq, ddq)  # type: ignore[arg-type]

    def gain(self, tau: float) -> float:
        """Weight of the controller's output at τ (s): 0 → 1 over the ramp (3u² − 2u³, no
        step in the torque or its rate), 1 after."""
        if tau >= self.ramp:
            return 1.0
        u = max(tau, 0.0) / self.ramp
        return u * u * (3.0 - 2.0 * u)


def _within(segment: QuinticSegment, speed: float, acceleration: float) -> bool:
    step = segment.duration / _SAMPLES
    for i in range(_SAMPLES + 1):
        _, v, a = segment.at(i * step)
        if abs(v) > speed or abs(a) > acceleration:
            return False
    return True


def plan_approach(q: Vec3, first: Setpoint, limits: ApproachLimits, period: float) -> Approach:
    """The approach from joints at `q` (rad, rad, m) to the set point `first`, a whole number
    of `period`s (s) long; `ApproachError` when no duration up to a minute keeps within the
    limits."""
    check_reachable(first, limits)
    speed = tuple(limits.max_speed[j] * _MARGIN for j in range(3))
    accel = tuple(limits.max_acceleration[j] * _ACCELERATION_MARGIN for j in range(3))
    # Lower bounds: the mean speed over the move, and the velocity change, within the limits.
    shortest = max(
        max(abs(first.q[j] - q[j]) / speed[j], abs(first.dq[j]) / accel[j]) for j in range(3)
    )
    cycles = max(1, math.ceil(shortest / period - 1e-9))
    ramp = math.ceil(limits.gain_ramp / period - 1e-9)
    while cycles * period <= _LONGEST_S:
        duration = cycles * period
        segments = tuple(
            QuinticSegment.between(
                (q[j], 0.0, 0.0), (first.q[j], first.dq[j], first.ddq[j]), duration
            )
            for j in range(3)
        )
        if all(_within(segments[j], speed[j], accel[j]) for j in range(3)):
            return Approach(segments, ramp + cycles, ramp * period)
        cycles += max(1, cycles // 50)  # 2 % longer each try
    raise ApproachError(
        f"no approach within the limits in {_LONGEST_S:g} s from {list(q)} to {list(first.q)}"
    )
