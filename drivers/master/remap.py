"""Writing a PDO's communication and mapping parameters over SDO, and reading them back.

The procedure is CiA 301's for remapping a PDO over SDO: invalidate the
COB-ID, clear the entry count, write the entries, write the count, validate the COB-ID. Real
drives ship other mappings, so the bench always writes its own and reads it back: a drive that
accepts a write but keeps another value (or silently truncates) is caught at boot, not by a
wrong torque at run time.
"""

from dataclasses import dataclass

from drivers.codec.pdo import (
    COB_ID_INVALID,
    COB_ID_NO_RTR,
    SUB_COB_ID,
    SUB_EVENT_TIMER,
    SUB_INHIBIT_TIME,
    SUB_TRANSMISSION_TYPE,
    PdoEntry,
)
from drivers.master.errors import object_name
from drivers.master.sdo_client import SdoClient


@dataclass(frozen=True, slots=True)
class PdoSetup:
    """One PDO as the bench wants it: its parameter objects, COB-ID, mapping and timing.

    `inhibit_100us` (inhibit time, 100 µs units) and `event_timer_ms` (ms) are written only when
    not None: they mean something for event-driven TPDOs only.
    """

    comm_index: int  # 0x1400+n (RPDO) or 0x1800+n (TPDO)
    map_index: int  # 0x1600+n or 0x1A00+n
    cob_id: int
    entries: tuple[PdoEntry, ...]
    transmission_type: int
    inhibit_100us: int | None = None
    event_timer_ms: int | None = None


class RemapMismatch(Exception):
    """A PDO parameter read back differs from what was written."""

    def __init__(self, index: int, subindex: int, wrote: int, read: int) -> None:
        super().__init__(f"read back 0x{read:X} after writing 0x{wrote:X}")
        self.obj = object_name(index, subindex)
        self.wrote = wrote
        self.read = read


def write_pdo(sdo: SdoClient, setup: PdoSetup) -> None:
    """Write the PDO's parameters in CiA 301's order (raises SdoError)."""
    comm, mapping = setup.comm_index, setup.map_index
    sdo.write_u32(comm, SUB_COB_ID, setup.cob_id | COB_ID_INVALID)
    sdo.write_u8(comm, SUB_TRANSMISSION_TYPE, setup.transmission_type)
    if setup.inhibit_100us is not None:
        sdo.write_u16(comm, SUB_INHIBIT_TIME, setup.inhibit_100us)
    if setup.event_timer_ms is not None:
        sdo.write_u16(comm, SUB_EVENT_TIMER, setup.event_timer_ms)
    sdo.write_u8(mapping, 0, 0)
    for sub, entry in enumerate(setup.entries, start=1):
        sdo.write_u32(mapping, sub, entry.mapping_value())
    sdo.write_u8(mapping, 0, len(setup.entries))
    sdo.write_u32(comm, SUB_COB_ID, setup.cob_id)


def verify_pdo(sdo: SdoClient, setup: PdoSetup) -> None:
    """Read every written parameter back; raises RemapMismatch (or SdoError)."""
    comm, mapping = setup.comm_index, setup.map_index

    def expect(index: int, subindex: int, wrote: int, read: int) -> None:
        if read != wrote:
            raise RemapMismatch(index, subindex, wrote, read)

    # Bit 30 (RTR not allowed) is a property many devices report fixed: not the bench's business.
    expect(comm, SUB_COB_ID, setup.cob_id, sdo.read_u32(comm, SUB_COB_ID) & ~COB_ID_NO_RTR)
    expect(
        comm,
        SUB_TRANSMISSION_TYPE,
        setup.transmission_type,
        sdo.read_u8(comm, SUB_TRANSMISSION_TYPE),
    )
    if setup.inhibit_100us is not None:
        expect(comm, SUB_INHIBIT_TIME, setup.inhibit_100us, sdo.read_u16(comm, SUB_INHIBIT_TIME))
    if setup.event_timer_ms is not None:
        expect(comm, SUB_EVENT_TIMER, setup.event_timer_ms, sdo.read_u16(comm, SUB_EVENT_TIMER))
    expect(mapping, 0, len(setup.entries), sdo.read_u8(mapping, 0))
    for sub, entry in enumerate(setup.entries, start=1):
        expect(mapping, sub, entry.mapping_value(), sdo.read_u32(mapping, sub))
