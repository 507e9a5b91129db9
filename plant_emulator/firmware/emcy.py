"""The EMCY producer of one node, keeping 0x1001 error register, 0x1003 pre-defined error field
and 0x603F error code.

Components report errors here; the frames wait in `pending` until the drive collects them, which
lets the drive hold them back where CiA 301 forbids EMCY (NMT stopped). The error register keeps
its bits until `reset` (a successful fault reset or an NMT reset): it says that an error was
seen, the state machine says whether the drive still refuses to run.
"""

from drivers.cia402 import objects as obj
from drivers.codec import emcy_codes
from drivers.codec.emcy import (
    REGISTER_COMMUNICATION,
    REGISTER_CURRENT,
    REGISTER_GENERIC,
    REGISTER_MANUFACTURER,
    REGISTER_TEMPERATURE,
    REGISTER_VOLTAGE,
    Emcy,
    encode_emcy,
)
from drivers.codec.frame import Frame
from plant_emulator.firmware.drive_objects import ERROR_FIELD_SIZE
from plant_emulator.firmware.object_dictionary import ObjectDictionary

_REGISTER_BY_CLASS = {0x2: REGISTER_CURRENT, 0x3: REGISTER_VOLTAGE, 0x4: REGISTER_TEMPERATURE}


def register_bits(code: int) -> int:
    """The 0x1001 bits an error code sets: generic always, plus its class (CiA 301 §7.5.2.2)."""
    if code >> 8 in (0x81, 0x82):  # CAN communication and protocol errors
        return REGISTER_GENERIC | REGISTER_COMMUNICATION
    if code >> 8 == 0xFF:
        return REGISTER_GENERIC | REGISTER_MANUFACTURER
    return REGISTER_GENERIC | _REGISTER_BY_CLASS.get(code >> 12, 0)


class EmcyProducer:
    """Builds a node's EMCY frames and keeps its error register and error code."""

    def __init__(self, node: int, od: ObjectDictionary) -> None:
        self.node = node
        self._od = od
        self.pending: list[Frame] = []
        od.watch(obj.PREDEFINED_ERROR_FIELD, observer=self._on_error_field)

    def _on_error_field(self, _subindex: int, _value: object) -> None:
        # Only 0 may be written to sub 0 (its range): the field is cleared.
        self._record_errors(())

    def _errors(self) -> tuple[int, ...]:
        count = int(self._od.get(obj.PREDEFINED_ERROR_FIELD, 0))
        return tuple(int(self._od.get(obj.PREDEFINED_ERROR_FIELD, n)) for n in range(1, count + 1))

    def _record_errors(self, errors: tuple[int, ...]) -> None:
        errors = errors[:ERROR_FIELD_SIZE]
        self._od.set(obj.PREDEFINED_ERROR_FIELD, 0, len(errors))
        for n in range(1, ERROR_FIELD_SIZE + 1):
            self._od.set(obj.PREDEFINED_ERROR_FIELD, n, errors[n - 1] if n <= len(errors) else 0)

    def report(self, code: int, *, fault: bool) -> None:
        """Queue the EMCY of `code`; a fault also becomes 0x603F, the drive's last fault."""
        register = int(self._od.get(obj.ERROR_REGISTER)) | register_bits(code)
        self._od.set(obj.ERROR_REGISTER, 0, register)
        # 0x1003: the newest error in sub 1 (CiA 301); an error reset does not clear it.
        self._record_errors((code, *self._errors()))
        if fault:
            self._od.set(obj.ERROR_CODE, 0, code)
        self.pending.append(encode_emcy(self.node, Emcy(code, register)))

    def reset(self) -> None:
        """Clear 0x1001 and 0x603F and queue the error-reset EMCY (code 0x0000)."""
        self._od.set(obj.ERROR_REGISTER, 0, 0)
        self._od.set(obj.ERROR_CODE, 0, 0)
        self.pending.append(encode_emcy(self.node, Emcy(emcy_codes.NO_ERROR, 0)))

    def take(self) -> list[Frame]:
        """The queued frames, removed from the queue."""
        frames, self.pending = self.pending, []
        return frames
