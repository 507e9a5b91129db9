"""The drive's following-error check: window 0x6065, time out 0x6066, EMCY 0x8611.

In CST the drive has no position set-point of its own: the master sends the position the joint
should be at by a SYNC (0x607A target position, in RPDO2, docs/architecture.md §3) and the drive
compares it with the position it samples at that SYNC. Past the window for longer than the time out,
the drive faults. A window of 0 or 0xFFFFFFFF switches the check off (CiA 402-2), and so
does a demand that never comes (a master that does not map 0x607A).
"""

from drivers.cia402 import objects as obj
from drivers.codec.pdo import wrap_i32
from plant_emulator.firmware.object_dictionary import ObjectDictionary, Value

_DEMAND = (obj.TARGET_POSITION, 0)
_WINDOW = (obj.FOLLOWING_ERROR_WINDOW, 0)
_TIMEOUT = (obj.FOLLOWING_ERROR_TIMEOUT, 0)
# Times are multiples of the period in floating point: 0.43 − 0.38 s is 49.999… ms.
_TOLERANCE_MS = 1e-3


class FollowingErrorCheck:
    """Watches one drive's position against the demands the master sends."""

    def __init__(self, od: ObjectDictionary) -> None:
        self._values = od.values
        self._fresh = False  # a demand came since the last check
        self._since: float | None = None  # when the error first exceeded the window
        od.watch(obj.TARGET_POSITION, observer=self._on_demand)

    def _on_demand(self, _subindex: int, _value: Value) -> None:
        self._fresh = True

    def reset(self) -> None:
        """Forget the demands and the error so far (a reset, the drive leaving operation)."""
        self._fresh = False
        self._since = None

    def exceeded(self, now: float, position: int, enabled: bool) -> bool:
        """At a SYNC at `now` (s), with the position actual sampled there (counts): whether
        the error has been past the window for the time out, so that the drive must fault.
        Checked at each SYNC that brought a demand; `enabled`: in operation enabled."""
        if not self._fresh:
            return False
        self._fresh = False
        values = self._values
        window = int(values[_WINDOW])
        if not enabled or window in obj.FOLLOWING_ERROR_OFF:
            self._since = None
            return False
        if abs(wrap_i32(position - int(values[_DEMAND]))) <= window:
            self._since = None
            return False
        if self._since is None:
            self._since = now
        return (now - self._since) * 1000.0 + _TOLERANCE_MS >= int(values[_TIMEOUT])
