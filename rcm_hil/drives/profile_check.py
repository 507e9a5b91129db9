"""A drive profile checked against a drive's EDS: does the drive offer what the master does with
it (drivers.master.drive.Cia402Drive.configure, the cycle's PDOs)?

Each object the master reads, writes or maps must be in the EDS, of the data type the profile
expects, with the access the master needs, and PDO-mappable where the profile maps it. Values
the EDS gives as defaults that the profile fixes (device type, rated torque, CST in the
supported drive modes) must agree. Every mismatch is named; none means the profile fits.
"""

from dataclasses import dataclass
from pathlib import Path

import canopen
from canopen.objectdictionary import datatypes

from drivers.cia402 import objects as od
from drivers.codec.pdo import (
    RPDO_COMM,
    RPDO_MAP,
    SUB_COB_ID,
    SUB_EVENT_TIMER,
    SUB_INHIBIT_TIME,
    SUB_TRANSMISSION_TYPE,
    TPDO_COMM,
    TPDO_MAP,
)
from drivers.master.errors import object_name
from drivers.master.profile import DriveProfile, MappedObject

# Access rights as an EDS spells them (CiA 306); rww / rwr: read-write, mappable to RPDO / TPDO.
READABLE = frozenset({"ro", "rw", "rwr", "rww", "const"})
WRITABLE = frozenset({"rw", "wo", "rwr", "rww"})
TYPE_NAMES = {
    datatypes.BOOLEAN: "BOOLEAN",
    datatypes.INTEGER8: "INTEGER8",
    datatypes.INTEGER16: "INTEGER16",
    datatypes.INTEGER32: "INTEGER32",
    datatypes.UNSIGNED8: "UNSIGNED8",
    datatypes.UNSIGNED16: "UNSIGNED16",
    datatypes.UNSIGNED32: "UNSIGNED32",
    datatypes.VISIBLE_STRING: "VISIBLE_STRING",
}
_INTEGER = {
    (8, True): datatypes.INTEGER8,
    (16, True): datatypes.INTEGER16,
    (32, True): datatypes.INTEGER32,
    (8, False): datatypes.UNSIGNED8,
    (16, False): datatypes.UNSIGNED16,
    (32, False): datatypes.UNSIGNED32,
}
_U8, _I8, _U16, _I16, _U32, _I32 = (
    datatypes.UNSIGNED8,
    datatypes.INTEGER8,
    datatypes.UNSIGNED16,
    datatypes.INTEGER16,
    datatypes.UNSIGNED32,
    datatypes.INTEGER32,
)


@dataclass(frozen=True, slots=True)
class Need:
    """One object the master uses: where, of which type, how, and why."""

    index: int
    subindex: int
    data_type: int
    what: str  # for messages: "target torque (rpdo1)"
    write: bool = False  # the master writes it (else reads it)
    mapped: str | None = None  # "rpdo…" / "tpdo…" when the profile maps it


@dataclass(frozen=True, slots=True)
class Mismatch:
    """One way the drive's EDS does not fit the profile."""

    obj: str  # 0xIIII:SS
    what: str
    reason: str

    def __str__(self) -> str:
        return f"{self.obj} {self.what}: {self.reason}"


def _pdo_needs(profile: DriveProfile) -> list[Need]:
    needs: list[Need] = []
    for number, name in ((0, "rpdo1"), (1, "rpdo2"), (0, "tpdo1"), (1, "tpdo2")):
        receive = name.startswith("r")
        comm = (RPDO_COMM if receive else TPDO_COMM) + number
        mapping = (RPDO_MAP if receive else TPDO_MAP) + number
        needs += [
            Need(comm, SUB_COB_ID, _U32, f"{name} COB-ID", write=True),
            Need(comm, SUB_TRANSMISSION_TYPE, _U8, f"{name} transmission type", write=True),
            Need(mapping, 0, _U8, f"{name} number of mapped objects", write=True),
        ]
        if name == "tpdo2":  # event driven: the master sets its timing
            needs += [
                Need(comm, SUB_INHIBIT_TIME, _U16, f"{name} inhibit time", write=True),
                Need(comm, SUB_EVENT_TIMER, _U16, f"{name} event timer", write=True),
            ]
        objects: tuple[MappedObject, ...] = getattr(profile.pdo, name)
        needs += [
            Need(mapping, sub, _U32, f"{name} mapping entry {sub}", write=True)
            for sub in range(1, len(objects) + 1)
        ]
        needs += [
            Need(
                m.index,
                m.subindex,
                _INTEGER[(m.bits, m.signed)],
                f"mapped in {name}",
                write=receive,
                mapped=name,
            )
            for m in objects
        ]
    return needs


def needs_of(profile: DriveProfile) -> list[Need]:
    """Every object the master reads, writes or maps on a drive of `profile`, in boot order."""
    return [
        Need(od.DEVICE_TYPE, 0, _U32, "device type"),
        *(Need(od.IDENTITY, sub, _U32, f"identity sub {sub}") for sub in (1, 2, 3, 4)),
        Need(od.MOTOR_RATED_TORQUE, 0, _U32, "motor rated torque"),
        Need(od.POSITION_ACTUAL, 0, _I32, "position actual (checked before enable)"),
        *_pdo_needs(profile),
        Need(od.MODES_OF_OPERATION, 0, _I8, "modes of operation", write=True),
        Need(od.MODES_OF_OPERATION_DISPLAY, 0, _I8, "modes of operation display"),
        Need(od.MAX_TORQUE, 0, _U16, "max torque", write=True),
        Need(od.FOLLOWING_ERROR_WINDOW, 0, _U32, "following error window", write=True),
        Need(od.FOLLOWING_ERROR_TIMEOUT, 0, _U16, "following error time out", write=True),
        Need(od.PRODUCER_HEARTBEAT, 0, _U16, "producer heartbeat time", write=True),
        Need(od.CONSUMER_HEARTBEAT, 1, _U32, "consumer heartbeat time", write=True),
        Need(od.ABORT_CONNECTION_OPTION, 0, _I16, "abort connection option code", write=True),
        # the reference (drivers.master.homing.write_reference)
        Need(od.HOME_OFFSET, 0, _I32, "home offset", write=True),
        *(
            (Need(od.HOMING_METHOD, 0, _I8, "homing method", write=True),)
            if profile.homing.homing_mode
            else ()
        ),
        Need(od.STATUSWORD, 0, _U16, "statusword"),
    ]


def _type_name(code: int) -> str:
    return TYPE_NAMES.get(code, f"data type 0x{code:04X}")


def _check_need(need: Need, var: canopen.objectdictionary.ODVariable | None) -> list[str]:
    if var is None:
        return ["missing from the EDS"]
    reasons = []
    if var.data_type != need.data_type:
        reasons.append(
            f"{_type_name(var.data_type)} in the EDS, the profile expects "
            f"{_type_name(need.data_type)}"
        )
    access = (var.access_type or "").lower()
    if need.write and access not in WRITABLE:
        reasons.append(f"access {access} in the EDS, the master writes it")
    if not need.write and access not in READABLE:
        reasons.append(f"access {access} in the EDS, the master reads it")
    if need.mapped is not None and not var.pdo_mappable:
        reasons.append(f"not PDO-mappable in the EDS, the profile maps it in {need.mapped}")
    return reasons


def _default(var: canopen.objectdictionary.ODVariable | None) -> int | None:
    value = getattr(var, "default", None) if var is not None else None
    return value if isinstance(value, int) else None


def _check_values(profile: DriveProfile, eds: canopen.ObjectDictionary) -> list[Mismatch]:
    found = []
    device_type = _default(eds.get_variable(od.DEVICE_TYPE, 0))
    if device_type is not None and device_type != profile.device_type:
        found.append(
            Mismatch(
                object_name(od.DEVICE_TYPE, 0),
                "device type",
                f"0x{device_type:08X} in the EDS, the profile expects 0x{profile.device_type:08X}",
            )
        )
    rated = _default(eds.get_variable(od.MOTOR_RATED_TORQUE, 0))
    if profile.rated_torque_mnm and rated is not None and rated != profile.rated_torque_mnm:
        found.append(
            Mismatch(
                object_name(od.MOTOR_RATED_TORQUE, 0),
                "motor rated torque",
                f"{rated} mN·m in the EDS, the profile expects {profile.rated_torque_mnm} mN·m",
            )
        )
    modes = _default(eds.get_variable(od.SUPPORTED_DRIVE_MODES, 0))
    if modes is not None and not modes >> (od.MODE_CST - 1) & 1:
        found.append(
            Mismatch(
                object_name(od.SUPPORTED_DRIVE_MODES, 0),
                "supported drive modes",
                f"0x{modes:08X} in the EDS lacks bit {od.MODE_CST - 1}: no cyclic "
                f"synchronous torque",
            )
        )
    return found


def check_profile(profile: DriveProfile, eds: canopen.ObjectDictionary) -> list[Mismatch]:
    """Every way the drive the EDS describes does not fit `profile` (empty: it fits)."""
    found = []
    for need in needs_of(profile):
        var = eds.get_variable(need.index, need.subindex)
        found += [
            Mismatch(object_name(need.index, need.subindex), need.what, reason)
            for reason in _check_need(need, var)
        ]
    return found + _check_values(profile, eds)


def read_eds(path: Path) -> canopen.ObjectDictionary:
    """The EDS at `path` as `canopen` parses it (OSError, or ValueError and the parser's own
    errors for what is not an EDS)."""
    return canopen.import_od(str(path))
