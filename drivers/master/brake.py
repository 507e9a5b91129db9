"""What the master knows of a drive's holding brake: its delays and what the drive reports.

A drive profile's `brake` section (drivers.master.profile) holds these values. The drive
reports the brake holding in statusword bit 14 (manufacturer specific; the bench's emulated
drive sets it from the end of its engage delay to the end of its release delay).
"""

from dataclasses import dataclass, field

from drivers.cia402.states import Statusword


@dataclass(frozen=True, slots=True)
class BrakeParams:
    """A drive's holding brake: how long it takes to open and to close."""

    release_delay_ms: int = field(
        default=0,
        metadata={"doc": "time the brake takes to open after enable: tracking waits for the "
                  "drive to report it open, ms", "min": 0, "max": 10_000},
    )
    engage_delay_ms: int = field(
        default=20,
        metadata={"doc": "time the brake takes to close after the drive leaves operation "
                  "enabled: a protective stop waits at least this long, and for the drive to "
                  "report it closed, before it disables the drive, ms", "min": 0,
                  "max": 10_000},
    )


def brake_closed(statusword: int | None) -> bool:
    """Whether a statusword reports the brake holding (bit 14); False before the first."""
    return statusword is not None and bool(statusword & Statusword.BRAKE_CLOSED)
