"""The objects of an emulated CiA 402 servo drive with EPOS4-like defaults.

The PDO defaults are the EPOS4's, not the bench's: no default PDO carries torque, so the master
has to remap (and read back) as it must with a real drive. RPDO1 and TPDO1 are valid at boot,
the others are not. 0x60FF target velocity exists only because the EPOS4 default RPDO4 maps it:
it is stored and never acted upon (only CST and homing on the current position are emulated);
0x607A target position is the demand of the following-error check
(:mod:`plant_emulator.firmware.following_error`). 0x60FE:01 bit 0 is the holding brake's "set
brake" output, the drive's own (read-only to the bus).
"""

from drivers.cia402 import objects as obj
from drivers.codec import pdo
from plant_emulator.firmware.object_dictionary import (
    Access,
    DataType,
    ObjectDictionary,
    ObjectEntry,
)
from plant_emulator.firmware.params import DriveParams

SUPPORTED_MODES = frozenset({obj.MODE_HOMING, obj.MODE_CST})
MAPPING_SUBS = 8  # entries per mapping object: 8 × 8 bits fill a classical CAN frame
ERROR_FIELD_SIZE = 8  # 0x1003 keeps the newest 8 errors

_U8, _I8, _U16, _I16, _U32, _I32 = (
    DataType.U8,
    DataType.I8,
    DataType.U16,
    DataType.I16,
    DataType.U32,
    DataType.I32,
)
_RO, _RW, _CONST = Access.RO, Access.RW, Access.CONST


def _map(entries: tuple[tuple[int, int], ...]) -> tuple[int, ...]:
    """Mapping-object values for (index, bits) pairs, subindex 0 of each object."""
    return tuple(pdo.pack_mapping(index, 0, bits) for index, bits in entries)


# EPOS4 defaults (cia402.md "maxon EPOS4 defaults").
_RPDO_DEFAULT_MAPS = (
    _map(((obj.CONTROLWORD, 16),)),
    _map(((obj.CONTROLWORD, 16), (obj.MODES_OF_OPERATION, 8))),
    _map(((obj.CONTROLWORD, 16), (obj.TARGET_POSITION, 32))),
    _map(((obj.CONTROLWORD, 16), (0x60FF, 32))),
)
_TPDO_DEFAULT_MAPS = (
    _map(((obj.STATUSWORD, 16),)),
    _map(((obj.STATUSWORD, 16), (obj.MODES_OF_OPERATION_DISPLAY, 8))),
    _map(((obj.STATUSWORD, 16), (obj.POSITION_ACTUAL, 32))),
    _map(((obj.STATUSWORD, 16), (obj.VELOCITY_ACTUAL, 32))),
)
_TPDO1_INHIBIT_100US = 10  # EPOS4: TxPDO1 inhibit time 1 ms


def _var(
    index: int,
    name: str,
    dtype: DataType,
    access: Access,
    default: int | str,
    *,
    minimum: int | None = None,
    maximum: int | None = None,
    mappable: bool = False,
    subindex: int = 0,
) -> ObjectEntry:
    return ObjectEntry(index, subindex, name, dtype, access, default, minimum, maximum, mappable)


def _mapping(index: int, name: str, defaults: tuple[int, ...]) -> list[ObjectEntry]:
    values = defaults + (0,) * (MAPPING_SUBS - len(defaults))
    return [
        _var(index, f"{name} number of entries", _U8, _RW, len(defaults), maximum=MAPPING_SUBS),
        *(
            _var(index, f"{name} entry {n + 1}", _U32, _RW, value, subindex=n + 1)
            for n, value in enumerate(values)
        ),
    ]


def _pdo_objects(params: DriveParams) -> list[ObjectEntry]:
    entries: list[ObjectEntry] = []
    for n in range(4):
        invalid = 0 if n == 0 else pdo.COB_ID_INVALID
        rpdo = f"RPDO{n + 1}"
        entries += [
            _var(pdo.RPDO_COMM + n, f"{rpdo} highest subindex", _U8, _CONST, 5),
            _var(
                pdo.RPDO_COMM + n,
                f"{rpdo} COB-ID",
                _U32,
                _RW,
                invalid | pdo.rpdo_cob_id(n + 1, params.node),
                subindex=1,
            ),
            _var(
                pdo.RPDO_COMM + n,
                f"{rpdo} transmission type",
                _U8,
                _RW,
                pdo.TRANSMISSION_EVENT_PROFILE,
                subindex=2,
            ),
            _var(
                pdo.RPDO_COMM + n,
                f"{rpdo} deadline (event timer), ms",
                _U16,
                _RW,
                params.rpdo_timeout_ms,
                subindex=5,
            ),
        ]
        entries += _mapping(pdo.RPDO_MAP + n, f"{rpdo} mapping", _RPDO_DEFAULT_MAPS[n])
        tpdo = f"TPDO{n + 1}"
        entries += [
            _var(pdo.TPDO_COMM + n, f"{tpdo} highest subindex", _U8, _CONST, 5),
            _var(
                pdo.TPDO_COMM + n,
                f"{tpdo} COB-ID",
                _U32,
                _RW,
                invalid | pdo.COB_ID_NO_RTR | pdo.tpdo_cob_id(n + 1, params.node),
                subindex=1,
            ),
            _var(
                pdo.TPDO_COMM + n,
                f"{tpdo} transmission type",
                _U8,
                _RW,
                pdo.TRANSMISSION_EVENT_PROFILE,
                subindex=2,
            ),
            _var(
                pdo.TPDO_COMM + n,
                f"{tpdo} inhibit time, 100 µs",
                _U16,
                _RW,
                _TPDO1_INHIBIT_100US if n == 0 else 0,
                subindex=3,
            ),
            _var(pdo.TPDO_COMM + n, f"{tpdo} event timer, ms", _U16, _RW, 0, subindex=5),
        ]
        entries += _mapping(pdo.TPDO_MAP + n, f"{tpdo} mapping", _TPDO_DEFAULT_MAPS[n])
    return entries


def _default_method(params: DriveParams) -> int:
    """0x6098 at power-on: the configured method; 37 for an absolute encoder, whose homing on
    the current position is the one a master may still ask of it."""
    method = params.homing.method
    return obj.HOMING_ON_POSITION if method == "absolute" else method


def build_drive_dictionary(params: DriveParams) -> ObjectDictionary:
    """Every object of the emulated drive, with the defaults of `params`."""
    identity = params.identity
    entries = [
        _var(obj.DEVICE_TYPE, "device type", _U32, _CONST, obj.DEVICE_TYPE_SERVO),
        _var(obj.ERROR_REGISTER, "error register", _U8, _RO, 0, mappable=True),
        # Writing 0 to sub 0 clears the field (CiA 301): no other count may be written.
        _var(
            obj.PREDEFINED_ERROR_FIELD,
            "pre-defined error field number of errors",
            _U8,
            _RW,
            0,
            maximum=0,
        ),
        *(
            _var(
                obj.PREDEFINED_ERROR_FIELD,
                f"pre-defined error field standard error {n}",
                _U32,
                _RO,
                0,
                subindex=n,
            )
            for n in range(1, ERROR_FIELD_SIZE + 1)
        ),
        _var(
            obj.DEVICE_NAME,
            "manufacturer device name",
            DataType.VISIBLE_STRING,
            _CONST,
            params.name,
        ),
        _var(obj.CONSUMER_HEARTBEAT, "consumer heartbeat highest subindex", _U8, _CONST, 1),
        _var(
            obj.CONSUMER_HEARTBEAT,
            "consumer heartbeat time (node << 16 | ms)",
            _U32,
            _RW,
            0,
            maximum=0x007FFFFF,
            subindex=1,
        ),
        _var(
            obj.PRODUCER_HEARTBEAT,
            "producer heartbeat time, ms",
            _U16,
            _RW,
            params.producer_heartbeat_ms,
        ),
        _var(obj.IDENTITY, "identity highest subindex", _U8, _CONST, 4),
        _var(obj.IDENTITY, "vendor id", _U32, _RO, identity.vendor_id, subindex=1),
        _var(obj.IDENTITY, "product code", _U32, _RO, identity.product_code, subindex=2),
        _var(obj.IDENTITY, "revision number", _U32, _RO, identity.revision, subindex=3),
        _var(obj.IDENTITY, "serial number", _U32, _RO, identity.serial, subindex=4),
        *_pdo_objects(params),
        _var(
            obj.ABORT_CONNECTION_OPTION,
            "abort connection option code",
            _I16,
            _RW,
            params.abort_connection_option,
            minimum=0,
            maximum=3,
        ),
        _var(obj.ERROR_CODE, "error code", _U16, _RO, 0, mappable=True),
        _var(obj.CONTROLWORD, "controlword", _U16, _RW, 0, mappable=True),
        _var(obj.STATUSWORD, "statusword", _U16, _RO, 0, mappable=True),
        _var(
            obj.QUICK_STOP_OPTION,
            "quick stop option code",
            _I16,
            _RW,
            params.quick_stop_option,
            minimum=0,
            maximum=8,
        ),
        _var(
            obj.FAULT_REACTION_OPTION,
            "fault reaction option code",
            _I16,
            _RW,
            params.fault_reaction_option,
            minimum=0,
            maximum=4,
        ),
        _var(obj.MODES_OF_OPERATION, "modes of operation", _I8, _RW, 0, mappable=True),
        _var(
            obj.MODES_OF_OPERATION_DISPLAY, "modes of operation display", _I8, _RO, 0, mappable=True
        ),
        _var(obj.POSITION_ACTUAL, "position actual value, increments", _I32, _RO, 0, mappable=True),
        _var(
            obj.HOME_OFFSET,
            "home offset, increments",
            _I32,
            _RW,
            params.homing.offset_counts,
            mappable=True,
        ),
        _var(obj.HOMING_METHOD, "homing method", _I8, _RW, _default_method(params), mappable=True),
        _var(obj.DIGITAL_OUTPUTS, "digital outputs highest subindex", _U8, _CONST, 1),
        _var(
            obj.DIGITAL_OUTPUTS,
            "physical outputs (bit 0: set brake)",
            _U32,
            _RO,
            obj.SET_BRAKE,
            mappable=True,
            subindex=1,
        ),
        _var(obj.FOLLOWING_ERROR_WINDOW, "following error window, increments", _U32, _RW, 2000),
        _var(obj.FOLLOWING_ERROR_TIMEOUT, "following error time out, ms", _U16, _RW, 10),
        _var(
            obj.VELOCITY_ACTUAL,
            "velocity actual value, drive velocity unit",
            _I32,
            _RO,
            0,
            mappable=True,
        ),
        _var(obj.TARGET_TORQUE, "target torque, ‰ of 0x6076", _I16, _RW, 0, mappable=True),
        _var(
            obj.MAX_TORQUE,
            "max torque, ‰ of 0x6076",
            _U16,
            _RW,
            params.max_torque_permille,
            mappable=True,
        ),
        # Read-only: the emulated motor's rating is a property of the plant, and it is the unit
        # of every torque on the wire, so the bus may read it but not redefine it.
        _var(
            obj.MOTOR_RATED_TORQUE, "motor rated torque, mN·m", _U32, _RO, params.rated_torque_mnm
        ),
        _var(obj.TORQUE_ACTUAL, "torque actual value, ‰ of 0x6076", _I16, _RO, 0, mappable=True),
        _var(
            obj.TARGET_POSITION,
            "target position, increments (in CST: the demand the "
            "following-error check compares with)",
            _I32,
            _RW,
            0,
            mappable=True,
        ),
        _var(
            obj.SOFTWARE_POSITION_LIMIT, "software position limit highest subindex", _U8, _CONST, 2
        ),
        _var(
            obj.SOFTWARE_POSITION_LIMIT,
            "min position limit, increments",
            _I32,
            _RW,
            DataType.I32.minimum,
            subindex=1,
        ),
        _var(
            obj.SOFTWARE_POSITION_LIMIT,
            "max position limit, increments",
            _I32,
            _RW,
            DataType.I32.maximum,
            subindex=2,
        ),
        _var(obj.TORQUE_OFFSET, "torque offset, ‰ of 0x6076", _I16, _RW, 0, mappable=True),
        _var(
            obj.INTERPOLATION_TIME_PERIOD,
            "interpolation time period highest subindex",
            _U8,
            _CONST,
            2,
        ),
        _var(
            obj.INTERPOLATION_TIME_PERIOD,
            "interpolation time period value",
            _U8,
            _RW,
            1,
            subindex=1,
        ),
        _var(
            obj.INTERPOLATION_TIME_PERIOD,
            "interpolation time index (10^index s)",
            _I8,
            _RW,
            -3,
            subindex=2,
        ),
        _var(
            0x60FF,
            "target velocity, drive velocity unit (stored, not acted upon)",
            _I32,
            _RW,
            0,
            mappable=True,
        ),
        _var(
            obj.SUPPORTED_DRIVE_MODES,
            "supported drive modes",
            _U32,
            _RO,
            sum(1 << (mode - 1) for mode in SUPPORTED_MODES),
        ),
    ]
    return ObjectDictionary(entries)
