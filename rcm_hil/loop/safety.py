"""Protective-stop decisions of the control loop (docs/faults.md).

Any fault that makes motion untrustworthy latches a protective stop with its cause; there is no
automatic re-enable. Commands beyond the torque limits are clamped and counted, a non-finite
command is never sent.
"""

import math
from dataclasses import dataclass, field

from bench_common.config_fields import field_doc
from drivers.master.events import (
    BootTimeout,
    BootUp,
    BusErrorSeen,
    EmcyReceived,
    HeartbeatLost,
    LeftOperation,
    NetworkEvent,
)
from rcm_hil.joint_values import Vec3


@dataclass(frozen=True, slots=True)
class SafetyLimits:
    """Limits the control loop enforces, joint side, SI units."""

    q_min: Vec3 = field(
        default=(-1.2, -1.2, -0.05),
        metadata=field_doc("lowest allowed joint position, rad, rad, m"),
    )
    q_max: Vec3 = field(
        default=(1.2, 1.2, 0.25),
        metadata=field_doc("highest allowed joint position, rad, rad, m"),
    )
    dq_max: Vec3 = field(
        default=(1.5, 1.5, 0.08),
        metadata=field_doc(
            "largest allowed joint speed, rad/s, rad/s, m/s (paper: < π/3, 30 mm/s)", 0.0
        ),
    )
    tau_max: Vec3 = field(
        default=(60.0, 60.0, 300.0),
        metadata=field_doc("joint torque command clamp, N·m, N·m, N", 0.0),
    )
    tracking_error_max: Vec3 = field(
        default=(0.2, 0.2, 0.02),
        metadata=field_doc("largest allowed |q − q_ref| (following error), rad, rad, m", 0.0),
    )
    max_consecutive_missing: int = field(
        default=20,
        metadata=field_doc(
            "cycles in a row in which no TPDO1 of a drive arrived at all, before a "
            "stop (late samples are used a cycle later and are no losses; isolated "
            "losses are tolerated: control goes on with the latest sample)",
            1,
        ),
    )

    def __post_init__(self) -> None:
        for joint, (low, high) in enumerate(zip(self.q_min, self.q_max, strict=True)):
            if low >= high:
                raise ValueError(f"q_min[{joint}] = {low} is not below q_max[{joint}] = {high}")


@dataclass(frozen=True, slots=True)
class StopCause:
    """Why a run stopped: a short kind (for the summary) and a sentence naming the culprit."""

    kind: str
    detail: str

    def __str__(self) -> str:
        return f"{self.kind}: {self.detail}"


_JOINTS = ("joint 5", "joint 6", "joint 7")


def clamp_command(tau: Vec3, limits: SafetyLimits) -> tuple[Vec3, bool] | StopCause:
    """The command clamped to ±tau_max and whether it was; a StopCause for NaN or ±Inf."""
    clamped = False
    out = []
    for joint, (value, bound) in enumerate(zip(tau, limits.tau_max, strict=True)):
        if not math.isfinite(value):
            return StopCause("non-finite command", f"{_JOINTS[joint]} torque command is {value}")
        if value > bound:
            value, clamped = bound, True
        elif value < -bound:
            value, clamped = -bound, True
        out.append(value)
    return (out[0], out[1], out[2]), clamped


def check_motion(q: Vec3, dq: Vec3, e: Vec3, limits: SafetyLimits) -> StopCause | None:
    """A StopCause when a joint is outside its position or speed limit or too far off its
    reference, or when a value is not finite (which no comparison below would catch), else
    None."""
    for name, values in (("position", q), ("speed", dq), ("tracking error", e)):
        for j, value in enumerate(values):
            if not math.isfinite(value):
                return StopCause("non-finite value", f"{_JOINTS[j]} {name} is {value}")
    for j in range(3):
        if not limits.q_min[j] <= q[j] <= limits.q_max[j]:
            return StopCause(
                "position limit",
                f"{_JOINTS[j]} at {q[j]:.4g} outside [{limits.q_min[j]}, {limits.q_max[j]}]",
            )
        if abs(dq[j]) > limits.dq_max[j]:
            return StopCause(
                "velocity limit", f"{_JOINTS[j]} speed {dq[j]:.4g} beyond {limits.dq_max[j]}"
            )
        if abs(e[j]) > limits.tracking_error_max[j]:
            return StopCause(
                "following error",
                f"{_JOINTS[j]} tracking error {e[j]:.4g} beyond {limits.tracking_error_max[j]}",
            )
    return None


def stop_cause_of(event: NetworkEvent) -> StopCause | None:
    """The protective stop a network event demands, None for one that is only recorded
    (heartbeats seen, state changes, error passive, bad frames — counted, not interpreted)."""
    if isinstance(event, EmcyReceived):
        if event.emcy.code == 0:
            return None  # error reset
        return StopCause("EMCY", f"node {event.node}: {event.emcy.describe()}")
    if isinstance(event, HeartbeatLost | BootTimeout):
        return StopCause("heartbeat lost", event.describe())
    if isinstance(event, BootUp):
        return StopCause("drive rebooted", event.describe())
    if isinstance(event, LeftOperation):
        return StopCause("drive left operation", event.describe())
    if isinstance(event, BusErrorSeen) and event.bus_off:
        return StopCause("bus-off", event.describe())
    if isinstance(event, BusErrorSeen) and event.send_failed:
        return StopCause("bus fault", event.describe())
    return None
