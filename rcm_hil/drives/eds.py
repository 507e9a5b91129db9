"""An emulated drive's object dictionary as an EDS file (CiA 306), written by `canopen`.

The EDS says what the emulated drive offers (objects, data types, access, PDO mapping) as a real
drive's EDS does, so that `rcm-hil drives check-profile` checks a profile against either the
same way. Signed defaults are written in decimal: `canopen` reads a negative hex default back
as none.
"""

from pathlib import Path

import canopen
from canopen.objectdictionary import ODArray, ODRecord, ODVariable, datatypes

from plant_emulator.firmware.drive_objects import build_drive_dictionary
from plant_emulator.firmware.object_dictionary import DataType, ObjectEntry
from plant_emulator.firmware.params import DriveParams
from rcm_hil.config.errors import ConfigError

DATA_TYPES = {
    DataType.U8: datatypes.UNSIGNED8,
    DataType.I8: datatypes.INTEGER8,
    DataType.U16: datatypes.UNSIGNED16,
    DataType.I16: datatypes.INTEGER16,
    DataType.U32: datatypes.UNSIGNED32,
    DataType.I32: datatypes.INTEGER32,
    DataType.VISIBLE_STRING: datatypes.VISIBLE_STRING,
}
_ARRAYS = frozenset({0x1003, 0x1016, 0x607D})  # CiA 301/402: ARRAY; other multi-sub: RECORD
_PDO_COUNT = 4


# EDS files are ASCII (CiA 306); the emulator's names carry units in Unicode.
_ASCII = str.maketrans({"·": ".", "µ": "u", "‰": "permille", "→": "->"})


def _ascii(name: str) -> str:
    return name.translate(_ASCII).encode("ascii", "replace").decode("ascii")


def _variable(entry: ObjectEntry) -> ODVariable:
    var = ODVariable(_ascii(entry.name), entry.index, entry.subindex)
    var.data_type = DATA_TYPES[entry.dtype]
    var.access_type = entry.access.value
    var.pdo_mappable = entry.pdo_mappable
    signed = entry.dtype.signed or isinstance(entry.default, str)
    var.default_raw = str(entry.default) if signed else f"0x{entry.default:X}"
    if entry.minimum is not None:
        var.min = entry.minimum
    if entry.maximum is not None:
        var.max = entry.maximum
    return var


def drive_object_dictionary(params: DriveParams) -> canopen.ObjectDictionary:
    """The emulated drive's objects as a `canopen` object dictionary."""
    entries: dict[int, list[ObjectEntry]] = {}
    for entry in build_drive_dictionary(params):
        entries.setdefault(entry.index, []).append(entry)
    od = canopen.ObjectDictionary()
    for index, subs in sorted(entries.items()):
        if len(subs) == 1 and subs[0].subindex == 0:
            od.add_object(_variable(subs[0]))
            continue
        # Sub 0 of a record is its highest subindex; the emulator names it after the record.
        name = subs[0].name.removesuffix(" highest subindex").removesuffix(" number of entries")
        group = (ODArray if index in _ARRAYS else ODRecord)(_ascii(name), index)
        for entry in subs:
            group.add_member(_variable(entry))
        od.add_object(group)
    info = od.device_information
    identity = params.identity
    info.vendor_name = "RCM-HIL (emulated)"
    info.vendor_number = identity.vendor_id
    info.product_name = _ascii(params.name)
    info.product_number = identity.product_code
    info.revision_number = identity.revision
    info.nr_of_RXPDO = info.nr_of_TXPDO = _PDO_COUNT
    info.allowed_baudrates = {1_000_000}
    od.comments = (
        f"EDS of the emulated drive, node {params.node}, written by "
        f"rcm-hil emulate --export-eds from plant_emulator.firmware.drive_objects"
    )
    return od


def eds_name(params: DriveParams) -> str:
    """The file name of a drive's EDS: one per node."""
    return f"emulated_node{params.node}.eds"


def export_eds_file(params: DriveParams, directory: Path) -> Path:
    """Write the drive's EDS into `directory` (made if missing); its path. ConfigError (bad
    input) when the folder cannot be written."""
    path = directory / eds_name(params)
    try:
        directory.mkdir(parents=True, exist_ok=True)
        canopen.export_od(drive_object_dictionary(params), str(path), doc_type="eds")
    except OSError as exc:
        raise ConfigError(
            "--export-eds", "", f"{exc.filename or directory}: {exc.strerror or exc}"
        ) from None
    return path
