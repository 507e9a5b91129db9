"""A drive's holding brake and how its position is referenced: the values a drive profile
states (drivers.master.profile) and the emulated drive carries out (plant_emulator.firmware),
one type for both sides of the wire."""

from dataclasses import dataclass, field
from typing import Literal

from bench_common.config_fields import field_doc


@dataclass(frozen=True, slots=True)
class BrakeParams:
    """A spring-applied holding brake as the drive handles it (EPOS4-like): released on
    entering operation enabled, engaged on leaving it, with the brake's own delays."""

    release_delay_ms: int = field(
        default=0,
        metadata=field_doc(
            "time the brake takes to open after enable: the drive applies torque, "
            "and tracking starts, only once it has, ms",
            0,
            10_000,
        ),
    )
    engage_delay_ms: int = field(
        default=20,
        metadata=field_doc(
            "time the brake takes to close on leaving operation enabled: the drive "
            "keeps its torque until then and removes power after it, and a protective "
            "stop waits at least this long before it disables the drive, ms",
            0,
            10_000,
        ),
    )


@dataclass(frozen=True, slots=True)
class HomingParams:
    """How a drive's position is referenced."""

    method: int | Literal["absolute"] = field(
        default="absolute",
        metadata=field_doc(
            "`absolute`: an absolute encoder, position actual = raw + home offset "
            "0x607C at all times; a number: an incremental encoder referenced by CiA 402 "
            "homing mode with this method 0x6098 (37: on the current position)",
            -128,
            127,
        ),
    )
    offset_counts: int = field(
        default=0,
        metadata=field_doc(
            "home offset 0x607C: the position the drive reports at home, increments",
            -0x80000000,
            0x7FFFFFFF,
        ),
    )

    @property
    def homing_mode(self) -> bool:
        """Whether the drive is referenced in homing mode (a method number)."""
        return self.method != "absolute"
