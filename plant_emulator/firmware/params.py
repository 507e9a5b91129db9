"""Parameters of one emulated CiA 402 drive: identity, wire units, and the defaults of its options.

Each field carries `metadata["doc"]` (what it is, its unit) and, where it has one, a range in
`metadata["min"]` / `metadata["max"]`, for the strict YAML loader. The defaults follow the maxon
maxon EPOS4 firmware specification; `default_drive_params()` gives the bench's nodes 5, 6, 7 with
the rated torques of docs/rcm_model.md.
"""

from dataclasses import dataclass, field

from bench_common.config_fields import field_doc
from drivers.cia402.drive_options import BrakeParams, HomingParams


@dataclass(frozen=True, slots=True)
class Identity:
    """The identity record 0x1018."""

    vendor_id: int = field(
        default=0x00000000,
        metadata=field_doc(
            "0x1018:1 vendor id, 1; 0 = none assigned by CiA (an emulator)", low=0, high=0xFFFFFFFF
        ),
    )
    product_code: int = field(
        default=0x52434D07,  # "RCM", 0x07: a made-up code that no real product carries
        metadata=field_doc("0x1018:2 product code, 1", low=0, high=0xFFFFFFFF),
    )
    revision: int = field(
        default=0x00010000,
        metadata=field_doc(
            "0x1018:3 revision number (major << 16 | minor), 1", low=0, high=0xFFFFFFFF
        ),
    )
    serial: int = field(
        default=0, metadata=field_doc("0x1018:4 serial number, 1", low=0, high=0xFFFFFFFF)
    )


@dataclass(frozen=True, slots=True)
class DriveParams:
    """One emulated drive: its node, what it says it is, its units and its option defaults."""

    node: int = field(metadata=field_doc("CANopen node id, 1", low=1, high=127))
    rated_torque_mnm: int = field(
        metadata=field_doc(
            "0x6076 motor rated torque: the 1000 ‰ of torque values, mN·m", low=1, high=0xFFFFFFFF
        )
    )
    name: str = field(
        default="RCM-HIL emulated CiA 402 servo drive",
        metadata=field_doc(
            "0x1008 manufacturer device name (longer than 4 bytes: segmented upload)"
        ),
    )
    identity: Identity = field(default=Identity(), metadata=field_doc("0x1018 identity record"))
    max_torque_permille: int = field(
        default=2000,
        metadata=field_doc("0x6072 default max torque, ‰ of 0x6076", low=0, high=0xFFFF),
    )
    velocity_unit_rpm: float = field(
        default=1.0,
        metadata=field_doc(
            "one unit of 0x606C velocity actual, motor rpm (EPOS4: 1 rpm)", low=1e-9
        ),
    )
    producer_heartbeat_ms: int = field(
        default=0,
        metadata=field_doc("0x1017 default heartbeat period, ms; 0 = off", low=0, high=0xFFFF),
    )
    abort_connection_option: int = field(
        default=3,
        metadata=field_doc(
            "0x6007 default reaction to communication loss: 0 none, 1 fault, "
            "2 disable voltage, 3 quick stop",
            low=0,
            high=3,
        ),
    )
    quick_stop_option: int = field(
        default=6,
        metadata=field_doc(
            "0x605A default: 0 disable drive, 1–4 ramp then switch on disabled, "
            "5–8 ramp and stay in quick stop active",
            low=0,
            high=8,
        ),
    )
    fault_reaction_option: int = field(
        default=2,
        metadata=field_doc(
            "0x605E default: 0 torque off at once, 1–4 ramp the torque to zero", low=0, high=4
        ),
    )
    stop_torque_slope_permille_per_s: float = field(
        default=100_000.0,
        metadata=field_doc(
            "slope at which quick stop and fault reaction ramp the torque to zero, "
            "‰ of 0x6076 per s",
            low=1.0,
        ),
    )
    rpdo_timeout_ms: int = field(
        default=100,
        metadata=field_doc(
            "default RPDO deadline (0x1400+n:5) while operation is enabled, ms; 0 = not monitored",
            low=0,
            high=0xFFFF,
        ),
    )
    thermal_time_constant_s: float = field(
        default=20.0,
        metadata=field_doc(
            "the motor winding's thermal time constant of the drive's I²t model, s", low=1e-3
        ),
    )
    thermal_limit: float = field(
        default=1.0,
        metadata=field_doc(
            "I²t load at which the drive faults with EMCY 0x4210 (over-temperature), "
            "in units of the load the rated torque held forever gives, 1",
            low=1e-3,
        ),
    )
    brake: BrakeParams | None = field(
        default=BrakeParams(),
        metadata=field_doc(
            "the motor's holding brake; null: none (the plant's brake torque then never acts)"
        ),
    )
    homing: HomingParams = field(
        default=HomingParams(), metadata=field_doc("encoder kind and homing defaults")
    )


def default_drive_params() -> tuple[DriveParams, DriveParams, DriveParams]:
    """The bench's drives of joints 5, 6, 7 (docs/rcm_model.md: 200, 200, 50 mN·m rated)."""
    return (
        DriveParams(
            node=5,
            rated_torque_mnm=200,
            name="RCM-HIL emulated CiA 402 drive, joint 5",
            identity=Identity(serial=5),
        ),
        DriveParams(
            node=6,
            rated_torque_mnm=200,
            name="RCM-HIL emulated CiA 402 drive, joint 6",
            identity=Identity(serial=6),
        ),
        DriveParams(
            node=7,
            rated_torque_mnm=50,
            name="RCM-HIL emulated CiA 402 drive, joint 7",
            identity=Identity(serial=7),
        ),
    )
