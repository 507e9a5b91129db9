"""Drive faults the emulator injects: what one emulated drive does wrong, and when.

Text form, the grammar of the bus faults (:mod:`drivers.transport.faults`):
``kind:key=value,…`` with keys ``node`` (required), ``at`` (bench time it starts, s), ``duration``
(s it lasts, for the kinds that last; default to the end) and ``code`` (kind emcy)::

    silent:node=6,at=0.5          the node stops sending: heartbeat, TPDOs, EMCY (a cut wire)
    reboot:node=5,at=0.5          the node resets itself: boot-up, pre-operational
    emcy:node=5,at=0.5,code=0x2310    an error the drive detects (0x2310 over-current, 0x4210
                                  over-temperature …): EMCY, fault reaction, fault
    sync_lost:node=7,at=0.5,duration=0.05   the node sees no SYNC: no TPDO while it lasts
    locked:node=6,at=0.5          the node's joint runs into an obstacle: a mechanical stop
                                  where it is, against its direction of motion, to the end
    encoder_frozen:node=5,at=0.5  the node's encoder reads the same count from then on (a
                                  broken or slipping encoder): position actual frozen,
                                  velocity actual 0
    encoder_spike:node=5,at=0.5,counts=100000   one sample of position actual off by
                                  ``counts`` (an encoder glitch), the next ones true again
    dead:node=6                   from power-on the node sends nothing (a drive that never
                                  boots: unpowered, unplugged)
    sdo_silent:node=6             from power-on the node answers no SDO request (its SDO
                                  server hangs): the boot's SDO set-up times out
    torque_limit:node=6,at=0.5,permille=300   the drive lowers its own max torque 0x6072 to
                                  ``permille`` ‰ (a derating, as for heat): what it is sent
                                  beyond it is clamped, statusword bit 11 set while it is
"""

from dataclasses import dataclass, replace
from typing import Literal, get_args

from drivers.codec import emcy_codes
from drivers.transport.faults import split_rule
from plant_emulator.params import PlantParams

DriveFaultKind = Literal[
    "silent",
    "reboot",
    "emcy",
    "sync_lost",
    "locked",
    "encoder_frozen",
    "encoder_spike",
    "dead",
    "sdo_silent",
    "torque_limit",
]
DRIVE_FAULT_KINDS: tuple[str, ...] = get_args(DriveFaultKind)
_LASTING = ("silent", "sync_lost", "encoder_frozen")
FROM_POWER_ON = ("dead", "sdo_silent")


@dataclass(frozen=True, slots=True)
class DriveFault:
    """One drive fault: its kind, node, start (bench time, s), how long it lasts (s, None: to
    the end), for ``emcy`` the EMCY error code, for ``encoder_spike`` the counts it adds, for
    ``torque_limit`` the max torque it sets (‰ of 0x6076)."""

    kind: DriveFaultKind
    node: int
    at: float = 0.0
    duration: float | None = None
    code: int = emcy_codes.OVER_CURRENT
    counts: int = 0
    permille: int | None = None

    def __post_init__(self) -> None:
        if self.kind not in DRIVE_FAULT_KINDS:
            raise ValueError(f"unknown drive fault {self.kind!r}; one of {DRIVE_FAULT_KINDS}")
        if not 1 <= self.node <= 127:
            raise ValueError(f"{self.kind}: node {self.node} outside 1..127")
        if not self.at >= 0.0:
            raise ValueError(f"{self.kind}: at={self.at} s must be ≥ 0")
        if self.kind in FROM_POWER_ON and self.at:
            raise ValueError(
                f"{self.kind}: at={self.at}: it holds from power-on, before bench time 0"
            )
        if self.duration is not None and (self.kind not in _LASTING or not self.duration > 0):
            raise ValueError(
                f"{self.kind}: duration={self.duration} needs a kind that lasts "
                f"({', '.join(_LASTING)}) and a value above 0 s"
            )
        if not emcy_codes.GENERIC <= self.code <= 0xFFFF:
            raise ValueError(f"{self.kind}: code 0x{self.code:X} is not an EMCY error code")
        if (self.kind == "encoder_spike") != (self.counts != 0):
            raise ValueError(
                f"{self.kind}: counts={self.counts} needs kind encoder_spike, "
                f"which needs counts other than 0"
            )
        if (self.kind == "torque_limit") != (self.permille is not None) or not (
            self.permille is None or 0 <= self.permille <= 0xFFFF
        ):
            raise ValueError(
                f"{self.kind}: permille={self.permille} needs kind torque_limit, "
                f"which needs a permille of 0..65535 (0x6072 is u16)"
            )

    def active(self, t: float) -> bool:
        """Whether a lasting fault holds at bench time ``t`` (s)."""
        return self.at <= t and (self.duration is None or t < self.at + self.duration)

    @classmethod
    def parse(cls, text: str) -> "DriveFault":
        """:raises ValueError: naming the rule and what is wrong with it."""
        try:
            kind, texts = split_rule(text, _PARSERS)
            values = {key: _PARSERS[key](value) for key, value in texts.items()}
            if "node" not in values:
                raise ValueError("node= is required")
            return cls(kind, **values)  # type: ignore[arg-type]
        except ValueError as exc:
            raise ValueError(f"fault {text!r}: {exc}") from None


_PARSERS = {
    "node": lambda v: int(v, 0),
    "at": float,
    "duration": float,
    "code": lambda v: int(v, 0),
    "counts": lambda v: int(v, 0),
    "permille": lambda v: int(v, 0),
}


def obstacle(params: PlantParams, joint: int, q: float, dq: float) -> PlantParams:
    """The plant with a mechanical stop on ``joint`` (0, 1, 2: joints 5, 6, 7) at position
    ``q`` (rad or m) against its motion ``dq`` (rad/s or m/s): the joint may back away from
    it, not go on (an inelastic end stop, as the plant's own)."""
    old = params.joints[joint]
    stop = replace(old, q_max=q) if dq >= 0.0 else replace(old, q_min=q)
    joints = tuple(stop if i == joint else j for i, j in enumerate(params.joints))
    q0 = tuple(q if i == joint else x for i, x in enumerate(params.q0))  # only read at start
    return replace(params, joints=joints, q0=q0)  # type: ignore[arg-type]
