"""What the master knows of a drive's holding brake: what the drive reports of it.

A drive profile's `brake` section (drivers.cia402.drive_options.BrakeParams) gives its delays.
The drive reports the brake holding in statusword bit 14 (manufacturer specific; the bench's
emulated drive sets it from the end of its engage delay to the end of its release delay).
"""

from drivers.cia402.states import Statusword


def brake_closed(statusword: int | None) -> bool:
    """Whether a statusword reports the brake holding (bit 14); False before the first."""
    return statusword is not None and bool(statusword & Statusword.BRAKE_CLOSED)
