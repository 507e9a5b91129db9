"""The values the bench publishes as telemetry, one frozen dataclass per topic.

SI units; vectors are ``Vec3`` in joint order 5, 6, 7: positions (rad, rad, m), velocities
(rad/s, rad/s, m/s), torques and forces (N·m, N·m, N). The per-topic sequence number ``seq``
and the bench time ``t`` are not fields: the publisher adds them to every message.
"""

from dataclasses import dataclass
from typing import Literal

from rcm_hil.joint_values import Vec3

#: Levels of ``foxglove.Log`` (its ``level`` enum), so Foxglove shows events as log lines.
LOG_LEVELS: dict[str, int] = {"debug": 1, "info": 2, "warning": 3, "error": 4, "fatal": 5}
LogLevel = Literal["debug", "info", "warning", "error", "fatal"]


@dataclass(frozen=True, slots=True)
class ControllerState:
    """One control cycle as the controller saw it.

    q_ref, dq_ref: setpoint; q, dq: measurement; e = q − q_ref; s: sliding variable;
    tau: commanded joint torque/force; tau_actual: the torque the drives report for this SYNC
    (torque actual 0x6077 through the transmissions); f_hat: friction estimate (FSMCC only,
    else ``None``); theta: adaptive fuzzy consequents per compensated joint (FSMCC only, else
    ``None``);
    period: time since the previous cycle (s); latency: SYNC → last TPDO (s), ``None`` when a
    TPDO was missing at the deadline; compute: control law time (s); late: the cycle missed its
    deadline.
    """

    q_ref: Vec3
    dq_ref: Vec3
    q: Vec3
    dq: Vec3
    e: Vec3
    s: Vec3
    tau: Vec3
    tau_actual: Vec3
    f_hat: Vec3 | None
    theta: tuple[tuple[float, ...], ...] | None
    period: float
    latency: float | None
    compute: float
    late: bool
    approach: bool = False


@dataclass(frozen=True, slots=True)
class PlantTruth:
    """The emulator's true joint state: q, dq; friction and motor_torque at the joint (N·m, N)."""

    q: Vec3
    dq: Vec3
    friction: Vec3
    motor_torque: Vec3


@dataclass(frozen=True, slots=True)
class Emcy:
    """A decoded CANopen emergency: error code (u16), error register (u8), its meaning."""

    code: int
    register: int
    text: str


@dataclass(frozen=True, slots=True)
class DriveStatus:
    """One drive's CiA 402 state: node id, state name, raw statusword, the last EMCY or ``None``."""

    node: int
    state: str
    statusword: int
    emcy: Emcy | None


@dataclass(frozen=True, slots=True)
class Event:
    """Something an operator should read in the log: level, the emitter's name, a message."""

    level: LogLevel
    name: str
    message: str

    def __post_init__(self) -> None:
        if self.level not in LOG_LEVELS:
            raise ValueError(f"event level {self.level!r}: one of {tuple(LOG_LEVELS)}")


PROTECTIVE_STOP = "protective stop"
"""The name of the ``/events`` record with which the control loop latches a protective stop
(the analysis times the reaction by it)."""


def fault_injected(what: str, t: float) -> Event:
    """The ``/events`` record of an injected fault as it fires: what and where, at bench time
    ``t`` (s)."""
    return Event("warning", "fault injected", f"{what} at bench time {t:.3f} s")
