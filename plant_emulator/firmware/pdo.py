"""The PDOs of one node: remapping rules, RPDO reception and TPDO production (CiA 301 §7.2.2).

Remapping follows CiA 301: a PDO's mapping and inhibit time change only while its COB-ID has
bit 31 (invalid) set, the mapping's entries only while its sub 0 is 0, every entry must name a
mappable object of the right length (RPDOs: writable ones), and the mapped total must fit in
64 bits. Refusals raise `SdoAbortError`, which the SDO server turns into the abort frame.

RPDOs of transmission type 0..240 are kept and applied at the next SYNC, types 254/255 at once.
A short RPDO is not processed (EMCY 0x8210), a long one is (EMCY 0x8220), each reported once
until a frame of the right length (or the other error) comes. Sub 5 of an RPDO's communication
object is its deadline: `timed_out` reports an RPDO that went quiet for longer (EMCY 0x8250).
TPDOs of type 1..240 go out on every n-th SYNC, type 0 at a SYNC when their data changed, types
254/255 when their data changed (inhibit time permitting) or their event timer ran out.
"""

from drivers.codec import emcy_codes, pdo, sdo_abort
from drivers.codec.frame import Frame
from drivers.codec.pdo import PdoCodec, PdoEntry
from plant_emulator.firmware.object_dictionary import (
    Access,
    ObjectDictionary,
    SdoAbortError,
    Value,
)

_VALID_TYPES = frozenset(range(241)) | {
    pdo.TRANSMISSION_EVENT_MANUFACTURER,
    pdo.TRANSMISSION_EVENT_PROFILE,
}
# COB-IDs CiA 301 §7.3.5 reserves (NMT, SYNC/EMCY, TIME, SDO, heartbeat, LSS).
_RESTRICTED_IDS = (
    (0x000, 0x07F),
    (0x101, 0x180),
    (0x581, 0x5FF),
    (0x601, 0x67F),
    (0x6E0, 0x6FF),
    (0x701, 0x77F),
    (0x780, 0x7FF),
)


def _is_valid(cob_id: int) -> bool:
    return not cob_id & pdo.COB_ID_INVALID


class _Channel:
    """What RPDOs and TPDOs share: their two objects, the remapping rules, the compiled codec."""

    receive: bool

    def __init__(self, od: ObjectDictionary, comm_index: int, map_index: int) -> None:
        self._od = od
        self.comm_index = comm_index
        self.map_index = map_index
        self.cob_id = 0
        self.valid = False
        self.transmission_type = 0
        self.codec = PdoCodec(())
        self.keys: tuple[tuple[int, int], ...] = ()
        od.watch(comm_index, guard=self._check_comm, observer=self._recompile)
        od.watch(map_index, guard=self._check_map, observer=self._recompile)
        self.compile()

    def compile(self) -> None:
        """Read the communication and mapping objects into the fast fields."""
        od = self._od
        cob_id = int(od.get(self.comm_index, pdo.SUB_COB_ID))
        self.valid = _is_valid(cob_id)
        self.cob_id = cob_id & 0x7FF
        self.transmission_type = int(od.get(self.comm_index, pdo.SUB_TRANSMISSION_TYPE))
        entries = []
        for subindex in range(1, int(od.get(self.map_index, 0)) + 1):
            index, sub, bits = pdo.unpack_mapping(int(od.get(self.map_index, subindex)))
            entries.append(PdoEntry(index, sub, bits, od.entry(index, sub).dtype.signed))
        self.codec = PdoCodec(tuple(entries))
        self.keys = tuple((e.index, e.subindex) for e in entries)

    def _recompile(self, _subindex: int, _value: Value) -> None:
        self.compile()

    def _check_comm(self, subindex: int, value: Value) -> None:
        value = int(value)
        current = int(self._od.get(self.comm_index, pdo.SUB_COB_ID))
        if subindex == pdo.SUB_COB_ID:
            if value & pdo.COB_ID_EXTENDED:
                raise SdoAbortError(sdo_abort.INVALID_VALUE, "29-bit PDO identifiers not supported")
            cob_id = value & 0x7FF
            if _is_valid(value):
                if _is_valid(current) and cob_id != current & 0x7FF:
                    raise SdoAbortError(sdo_abort.DEVICE_STATE, "COB-ID of a valid PDO")
                if any(low <= cob_id <= high for low, high in _RESTRICTED_IDS):
                    raise SdoAbortError(
                        sdo_abort.INVALID_VALUE, f"restricted COB-ID 0x{cob_id:03X}"
                    )
        elif subindex == pdo.SUB_TRANSMISSION_TYPE:
            if value not in _VALID_TYPES:
                raise SdoAbortError(sdo_abort.INVALID_VALUE, f"transmission type {value}")
        elif subindex == pdo.SUB_INHIBIT_TIME and _is_valid(current):
            raise SdoAbortError(sdo_abort.DEVICE_STATE, "inhibit time of a valid PDO")

    def _check_map(self, subindex: int, value: Value) -> None:
        value = int(value)
        if _is_valid(int(self._od.get(self.comm_index, pdo.SUB_COB_ID))):
            raise SdoAbortError(sdo_abort.DEVICE_STATE, "mapping of a valid PDO")
        if subindex == 0:
            bits = 0
            for entry_sub in range(1, value + 1):
                mapped = int(self._od.get(self.map_index, entry_sub))
                bits += self._check_mappable(mapped)
            if bits > 64:
                raise SdoAbortError(sdo_abort.PDO_TOO_LONG, f"{bits} bits mapped")
            return
        if int(self._od.get(self.map_index, 0)) != 0:
            raise SdoAbortError(sdo_abort.DEVICE_STATE, "mapping entry while sub 0 is not 0")
        if value:
            self._check_mappable(value)

    def _check_mappable(self, value: int) -> int:
        """Refuse an entry that names no mappable object of its length; its length in bits."""
        index, subindex, bits = pdo.unpack_mapping(value)
        try:
            entry = self._od.entry(index, subindex)
        except SdoAbortError:
            raise SdoAbortError(
                sdo_abort.NOT_MAPPABLE, f"0x{index:04X}:{subindex} absent"
            ) from None
        if not entry.pdo_mappable or bits != entry.dtype.bits:
            raise SdoAbortError(sdo_abort.NOT_MAPPABLE, f"0x{index:04X}:{subindex}/{bits} bits")
        if self.receive and entry.access is not Access.RW:
            raise SdoAbortError(sdo_abort.NOT_MAPPABLE, f"0x{index:04X}:{subindex} not writable")
        return bits


class Rpdo(_Channel):
    """One receive PDO."""

    receive = True

    def __init__(self, od: ObjectDictionary, number: int) -> None:
        self.pending: Frame | None = None
        self.deadline_s = 0.0
        self.last_rx: float | None = None  # None: not armed
        super().__init__(od, pdo.RPDO_COMM + number - 1, pdo.RPDO_MAP + number - 1)

    def compile(self) -> None:
        super().compile()
        self.deadline_s = int(self._od.get(self.comm_index, pdo.SUB_EVENT_TIMER)) / 1000.0
        self.pending = None
        self.last_rx = None
        self._length_error: int | None = None  # the length EMCY reported, until a good frame

    def receive_frame(self, frame: Frame, now: float) -> int | None:
        """Take an RPDO frame at `now` (s); the EMCY code of a length error, once, or None."""
        self.last_rx = now
        length, expected = len(frame.data), self.codec.length
        if length < expected:
            return self._length_problem(emcy_codes.PDO_TOO_SHORT)
        if pdo.is_synchronous(self.transmission_type):
            self.pending = frame
        else:
            self.apply(frame)
        if length > expected:
            return self._length_problem(emcy_codes.PDO_TOO_LONG)
        self._length_error = None
        return None

    def _length_problem(self, code: int) -> int | None:
        if self._length_error == code:
            return None
        self._length_error = code
        return code

    def apply(self, frame: Frame) -> None:
        """Write the mapped values; a value the dictionary refuses is dropped (no SDO to tell)."""
        od = self._od
        for (index, subindex), value in zip(self.keys, self.codec.decode(frame), strict=True):
            try:
                od.write(index, subindex, value)
            except SdoAbortError:
                continue


class Tpdo(_Channel):
    """One transmit PDO."""

    receive = False

    def __init__(self, od: ObjectDictionary, number: int) -> None:
        self.inhibit_s = 0.0
        self.event_timer_s = 0.0
        self.last_data: bytes | None = None
        self.last_sent = float("-inf")
        self.sync_count = 0
        self.requested = False
        super().__init__(od, pdo.TPDO_COMM + number - 1, pdo.TPDO_MAP + number - 1)

    def compile(self) -> None:
        super().compile()
        self.inhibit_s = int(self._od.get(self.comm_index, pdo.SUB_INHIBIT_TIME)) / 10_000.0
        self.event_timer_s = int(self._od.get(self.comm_index, pdo.SUB_EVENT_TIMER)) / 1000.0
        self.sync_count = 0
        self.last_data = None

    def frame(self) -> Frame:
        """The PDO with the mapped objects' current values."""
        values = self._od.values
        return self.codec.encode(self.cob_id, *[values[key] for key in self.keys])

    def sent(self, frame: Frame, now: float) -> Frame:
        self.last_data = frame.data
        self.last_sent = now
        self.requested = False
        return frame

    def on_sync(self, now: float) -> Frame | None:
        """The frame due at this SYNC (synchronous types only)."""
        kind = self.transmission_type
        if kind == pdo.TRANSMISSION_ACYCLIC_SYNC:
            frame = self.frame()
            if frame.data != self.last_data or self.requested:
                return self.sent(frame, now)
            return None
        self.sync_count += 1
        if self.sync_count < kind:
            return None
        self.sync_count = 0
        return self.sent(self.frame(), now)

    def on_event(self, now: float) -> Frame | None:
        """The frame due at `now` (s) by change or event timer (types 254/255 only)."""
        if now < self.last_sent + self.inhibit_s:
            return None  # a change waits for the inhibit time: the next check sends it
        frame = self.frame()
        timer = self.event_timer_s
        if (
            frame.data != self.last_data
            or self.requested
            or (timer and now >= self.last_sent + timer)
        ):
            return self.sent(frame, now)
        return None


class PdoSet:
    """RPDO1..4 and TPDO1..4 of one node."""

    def __init__(self, od: ObjectDictionary) -> None:
        self.rpdos = tuple(Rpdo(od, n) for n in range(1, 5))
        self.tpdos = tuple(Tpdo(od, n) for n in range(1, 5))
        self._by_cob_id: dict[int, Rpdo] = {}
        for channel in (*self.rpdos, *self.tpdos):
            od.watch(channel.comm_index, observer=self._reindex)
        self._reindex(0, 0)

    def reload(self) -> None:
        """Read every PDO object again (after an NMT reset restored the defaults)."""
        for channel in (*self.rpdos, *self.tpdos):
            channel.compile()
        self._reindex(0, 0)

    def _reindex(self, _subindex: int, _value: Value) -> None:
        self._by_cob_id = {r.cob_id: r for r in self.rpdos if r.valid}
        self._sync_tpdos = tuple(
            t for t in self.tpdos if t.valid and pdo.is_synchronous(t.transmission_type)
        )
        self._event_tpdos = tuple(
            t for t in self.tpdos if t.valid and not pdo.is_synchronous(t.transmission_type)
        )

    def rpdo(self, can_id: int) -> Rpdo | None:
        """The valid RPDO listening on `can_id`, if any."""
        return self._by_cob_id.get(can_id)

    def apply_pending(self) -> None:
        """Apply the synchronous RPDOs received since the last SYNC."""
        for rpdo in self.rpdos:
            frame = rpdo.pending
            if frame is not None:
                rpdo.pending = None
                rpdo.apply(frame)

    def request_events(self) -> None:
        """Have every event-driven TPDO sent at its next check (entering operational)."""
        for tpdo in self._event_tpdos:
            tpdo.requested = True

    def sync_frames(self, now: float) -> list[Frame]:
        """The TPDOs due at a SYNC at `now` (s): synchronous ones, then changed event ones."""
        frames = [f for t in self._sync_tpdos if (f := t.on_sync(now)) is not None]
        frames += self.event_frames(now)
        return frames

    def event_frames(self, now: float) -> list[Frame]:
        """The event-driven TPDOs due at `now` (s)."""
        return [f for t in self._event_tpdos if (f := t.on_event(now)) is not None]

    def timed_out(self, now: float, since: float) -> bool:
        """Whether an armed RPDO with a deadline has been silent past it at `now` (s), counting
        from `since` at the earliest; the RPDO is disarmed until its next frame."""
        late = False
        for rpdo in self.rpdos:
            last = rpdo.last_rx
            if last is not None and rpdo.deadline_s and now - max(last, since) > rpdo.deadline_s:
                rpdo.last_rx = None
                late = True
        return late
