"""A device's object dictionary: typed entries, their current values, and the checks of a write.

An entry is one index:subindex with a data type, an access right, an optional value range and a
PDO-mappable flag. Values live in one dict keyed by (index, subindex), so the PDO path reads and
writes them with a single lookup. Writes from the bus (SDO or RPDO) go through `write`, which
checks access, range and the guards other components register (a guard raises `SdoAbortError`
to refuse), then stores the value and calls the observers. The device's own updates (statusword,
actual values) use `set`, which checks nothing.
"""

import struct
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from enum import Enum

from drivers.codec import sdo_abort

Value = int | str
Guard = Callable[[int, Value], None]
"""Called with (subindex, value) before a write is stored; raises SdoAbortError to refuse it."""
Observer = Callable[[int, Value], None]
"""Called with (subindex, value) after a write was stored."""


class SdoAbortError(Exception):
    """A refused access, carrying its CiA 301 SDO abort code."""

    def __init__(self, code: int, reason: str = "") -> None:
        super().__init__(f"SDO abort 0x{code:08X}{': ' + reason if reason else ''}")
        self.code = code


class DataType(Enum):
    """CiA 301 basic data types the drive uses: (struct format, bits, minimum, maximum)."""

    U8 = ("<B", 8, 0, 0xFF)
    I8 = ("<b", 8, -0x80, 0x7F)
    U16 = ("<H", 16, 0, 0xFFFF)
    I16 = ("<h", 16, -0x8000, 0x7FFF)
    U32 = ("<I", 32, 0, 0xFFFFFFFF)
    I32 = ("<i", 32, -0x80000000, 0x7FFFFFFF)
    VISIBLE_STRING = ("", 0, 0, 0)

    def __init__(self, fmt: str, bits: int, minimum: int, maximum: int) -> None:
        self.struct = struct.Struct(fmt) if fmt else None
        self.bits = bits
        self.minimum = minimum
        self.maximum = maximum

    @property
    def signed(self) -> bool:
        return self.minimum < 0


class Access(Enum):
    """Access right of an entry over the bus."""

    RO = "ro"  # the device changes it, the bus only reads it
    RW = "rw"
    CONST = "const"


@dataclass(frozen=True, slots=True)
class ObjectEntry:
    """One index:subindex: its type, access, default and the range a write must respect."""

    index: int
    subindex: int
    name: str
    dtype: DataType
    access: Access
    default: Value
    minimum: int | None = None  # narrower than the type's range where the object says so
    maximum: int | None = None
    pdo_mappable: bool = False

    def encode(self, value: Value) -> bytes:
        """The value as it travels in an SDO or PDO (little endian, strings as ASCII)."""
        if self.dtype.struct is None:
            return str(value).encode("ascii")
        return self.dtype.struct.pack(value)

    def decode(self, data: bytes) -> Value:
        """The value `data` carries; raises SdoAbortError 0x06070010 on a wrong length."""
        if self.dtype.struct is None:
            try:
                return data.decode("ascii")
            except UnicodeDecodeError:
                raise SdoAbortError(sdo_abort.INVALID_VALUE, "not a visible string") from None
        if len(data) != self.dtype.struct.size:
            raise SdoAbortError(
                sdo_abort.LENGTH_MISMATCH, f"{len(data)} bytes for a {self.dtype.bits}-bit object"
            )
        return self.dtype.struct.unpack(data)[0]

    def check_range(self, value: Value) -> None:
        """Raise SdoAbortError 0x06090031 / 0x06090032 for a number outside the entry's range."""
        if isinstance(value, str):
            return
        high = self.dtype.maximum if self.maximum is None else self.maximum
        low = self.dtype.minimum if self.minimum is None else self.minimum
        if value > high:
            raise SdoAbortError(sdo_abort.VALUE_TOO_HIGH, f"{value} > {high}")
        if value < low:
            raise SdoAbortError(sdo_abort.VALUE_TOO_LOW, f"{value} < {low}")


class ObjectDictionary:
    """The entries of one device and their current values."""

    def __init__(self, entries: Iterable[ObjectEntry]) -> None:
        self._entries: dict[tuple[int, int], ObjectEntry] = {}
        self._indices: set[int] = set()
        for entry in entries:
            key = (entry.index, entry.subindex)
            if key in self._entries:
                raise ValueError(f"object 0x{entry.index:04X}:{entry.subindex} defined twice")
            entry.check_range(entry.default)
            self._entries[key] = entry
            self._indices.add(entry.index)
        self.values: dict[tuple[int, int], Value] = {
            key: entry.default for key, entry in self._entries.items()
        }
        self._guards: dict[int, list[Guard]] = {}
        self._observers: dict[int, list[Observer]] = {}

    def __iter__(self) -> Iterator[ObjectEntry]:
        return iter(self._entries.values())

    def entry(self, index: int, subindex: int) -> ObjectEntry:
        """The entry at index:subindex; SdoAbortError 0x06020000 / 0x06090011 when absent."""
        entry = self._entries.get((index, subindex))
        if entry is None:
            if index in self._indices:
                raise SdoAbortError(sdo_abort.NO_SUBINDEX, f"0x{index:04X}:{subindex}")
            raise SdoAbortError(sdo_abort.NO_OBJECT, f"0x{index:04X}")
        return entry

    def get(self, index: int, subindex: int = 0) -> Value:
        """The current value (KeyError for an entry that does not exist)."""
        return self.values[(index, subindex)]

    def set(self, index: int, subindex: int, value: Value) -> None:
        """The device's own update of a value: no access, range or guard check."""
        self.values[(index, subindex)] = value

    def watch(
        self, index: int, guard: Guard | None = None, observer: Observer | None = None
    ) -> None:
        """Register a guard (may refuse) and/or an observer (is told) for writes to `index`."""
        if guard is not None:
            self._guards.setdefault(index, []).append(guard)
        if observer is not None:
            self._observers.setdefault(index, []).append(observer)

    def write(self, index: int, subindex: int, value: Value) -> None:
        """A write from the bus: access, range and guards checked, then stored and observed."""
        entry = self.entry(index, subindex)
        if entry.access is not Access.RW:
            raise SdoAbortError(
                sdo_abort.READ_ONLY, f"0x{index:04X}:{subindex} {entry.access.value}"
            )
        entry.check_range(value)
        for guard in self._guards.get(index, ()):
            guard(subindex, value)
        self.values[(index, subindex)] = value
        for observer in self._observers.get(index, ()):
            observer(subindex, value)

    def read_bytes(self, index: int, subindex: int) -> bytes:
        """The encoded value of index:subindex, for an SDO upload."""
        entry = self.entry(index, subindex)
        return entry.encode(self.values[(index, subindex)])

    def write_bytes(self, index: int, subindex: int, data: bytes) -> None:
        """An SDO download: decode `data` by the entry's type, then `write`."""
        entry = self.entry(index, subindex)
        if entry.access is not Access.RW:
            raise SdoAbortError(
                sdo_abort.READ_ONLY, f"0x{index:04X}:{subindex} {entry.access.value}"
            )
        self.write(index, subindex, entry.decode(data))

    def restore_defaults(self, first_index: int, last_index: int) -> None:
        """Reset every value with first_index ≤ index ≤ last_index to its default (NMT reset)."""
        for key, entry in self._entries.items():
            if first_index <= key[0] <= last_index:
                self.values[key] = entry.default
