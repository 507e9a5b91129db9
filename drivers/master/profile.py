"""A drive model's profile: what the master maps, expects and works around on that model.

One profile per kind of drive (the emulated one, a generic CiA 402 servo, a maxon EPOS4), chosen
per joint (`joints[].drive.profile`). The master writes the profile's PDO mapping and reads it
back, writes its heartbeat times and abort connection option, checks its device type and rated
torque, applies its quirks, references the joint as `homing` says (drivers.master.homing) and
handles the holding brake `brake` describes (drivers.master.brake). The values are the wire's
(counts, ‰, ms), as the drive's own documentation gives them.
"""

from dataclasses import dataclass, field

from bench_common.config_fields import field_doc
from drivers.cia402 import objects as od
from drivers.cia402.drive_options import BrakeParams, HomingParams
from drivers.codec.pdo import PdoEntry

_BITS = (8, 16, 32)


@dataclass(frozen=True, slots=True)
class MappedObject:
    """One object a PDO carries: index, subindex, length and whether it is signed."""

    index: int = field(metadata=field_doc("object index (0x6064 …)", 0x1000, 0xFFFF))
    bits: int = field(metadata=field_doc("mapped length, bits: 8, 16 or 32"))
    signed: bool = field(metadata=field_doc("a signed integer (INTEGERn) rather than UNSIGNEDn"))
    subindex: int = field(default=0, metadata=field_doc("object subindex", 0, 255))

    def __post_init__(self) -> None:
        if self.bits not in _BITS:
            raise ValueError(f"0x{self.index:04X}: {self.bits} bits, expected 8, 16 or 32")

    @property
    def entry(self) -> PdoEntry:
        """The entry as the PDO codec and the remapping take it."""
        return PdoEntry(self.index, self.subindex, self.bits, self.signed)


def _mapped(entries: tuple[PdoEntry, ...]) -> tuple[MappedObject, ...]:
    return tuple(MappedObject(e.index, e.bits, e.signed, e.subindex) for e in entries)


# What the master decodes from each PDO, in this order (drivers.master.network): a profile may
# give other lengths (a drive that maps a 16-bit velocity), never other objects.
PDO_ROLES: dict[str, tuple[int, ...]] = {
    "rpdo1": (od.CONTROLWORD, od.TARGET_TORQUE),
    "rpdo2": (od.TARGET_POSITION,),
    "tpdo1": (od.POSITION_ACTUAL, od.VELOCITY_ACTUAL),
    "tpdo2": (od.STATUSWORD, od.TORQUE_ACTUAL),
}


@dataclass(frozen=True, slots=True)
class PdoMapping:
    """The four PDOs the bench maps (docs/architecture.md §3), as the drive takes their entries."""

    rpdo1: tuple[MappedObject, ...] = field(
        default=_mapped(od.RPDO1_MAPPING),
        metadata=field_doc("RPDO1, every SYNC: controlword 0x6040, target torque 0x6071"),
    )
    rpdo2: tuple[MappedObject, ...] = field(
        default=_mapped(od.RPDO2_MAPPING),
        metadata=field_doc("RPDO2, with a following-error window: target position 0x607A"),
    )
    tpdo1: tuple[MappedObject, ...] = field(
        default=_mapped(od.TPDO1_MAPPING),
        metadata=field_doc("TPDO1, every SYNC: position actual 0x6064, velocity actual 0x606C"),
    )
    tpdo2: tuple[MappedObject, ...] = field(
        default=_mapped(od.TPDO2_MAPPING),
        metadata=field_doc("TPDO2, on change: statusword 0x6041, torque actual 0x6077"),
    )

    def __post_init__(self) -> None:
        for name, indices in PDO_ROLES.items():
            mapped = tuple(m.index for m in getattr(self, name))
            if mapped != indices:
                want = ", ".join(f"0x{i:04X}" for i in indices)
                got = ", ".join(f"0x{i:04X}" for i in mapped) or "nothing"
                raise ValueError(f"{name} maps {got}; the master decodes {want} from it")
            if sum(m.bits for m in getattr(self, name)) > 64:
                raise ValueError(f"{name} maps more than 8 bytes")

    def entries(self, name: str) -> tuple[PdoEntry, ...]:
        """The PDO `name` (rpdo1 …) as codec entries."""
        return tuple(m.entry for m in getattr(self, name))


@dataclass(frozen=True, slots=True)
class Units:
    """The drive's position and velocity units (the torque's is ‰ of 0x6076 by CiA 402)."""

    counts_per_rev: int = field(
        default=4096,
        metadata=field_doc(
            "position 0x6064 increments per motor revolution (after quadrature); "
            "joints[].transmission.counts_per_rev must agree",
            1,
        ),
    )
    velocity_unit_rpm: float = field(
        default=1.0,
        metadata=field_doc(
            "motor rpm per unit of velocity 0x606C (EPOS4: 1 rpm); "
            "joints[].transmission.velocity_unit_rpm must agree",
            1e-12,
        ),
    )


@dataclass(frozen=True, slots=True)
class HeartbeatOptions:
    """Heartbeats between master and drive (CiA 301 0x1016, 0x1017)."""

    producer_ms: int = field(
        default=100, metadata=field_doc("drive's heartbeat period written to 0x1017, ms", 1, 65535)
    )
    timeout_ms: int = field(
        default=300,
        metadata=field_doc("master declares the drive lost after this silence, ms", 1, 65535),
    )
    consumer_ms: int = field(
        default=300,
        metadata=field_doc("drive's timeout for the master's heartbeat, 0x1016:01, ms", 1, 65535),
    )

    def __post_init__(self) -> None:
        if self.timeout_ms <= self.producer_ms:
            raise ValueError(
                f"heartbeat timeout {self.timeout_ms} ms must exceed the producer "
                f"period {self.producer_ms} ms"
            )


@dataclass(frozen=True, slots=True)
class Quirks:
    """What a drive model needs beyond CiA 402."""

    reset_communication_before_fault_reset: tuple[int, ...] = field(
        default=(),
        metadata=field_doc(
            "error codes 0x603F (EMCY) after which the drive takes a fault reset "
            "only after an NMT reset communication (EPOS4: 0x8120 CAN passive, 0x8130 "
            "heartbeat), 1",
            0,
            0xFFFF,
        ),
    )


@dataclass(frozen=True, slots=True)
class DriveProfile:
    """A drive model as the master boots it (the defaults: a generic CiA 402 servo drive)."""

    name: str = field(
        default="generic CiA 402 servo drive",
        metadata=field_doc("what the profile describes, for messages"),
    )
    device_type: int = field(
        default=od.DEVICE_TYPE_SERVO,
        metadata=field_doc(
            "expected 0x1000 device type (0x00020192: CiA 402 servo)", 0, 0xFFFFFFFF
        ),
    )
    pdo: PdoMapping = field(default=PdoMapping(), metadata=field_doc("the PDO mapping written"))
    units: Units = field(default=Units(), metadata=field_doc("position and velocity units"))
    rated_torque_mnm: int = field(
        default=0,
        metadata=field_doc(
            "motor rated torque 0x6076 the profile fixes, mN·m; 0: the joint's "
            "transmission.rated_torque alone says (it is checked at boot either way)",
            0,
            0xFFFFFFFF,
        ),
    )
    commissioning_torque_permille: int = field(
        default=100,
        metadata=field_doc(
            "on hardware, 0x6072 max torque and the loop's clamp are at most this, "
            "‰ of 0x6076, unless the joint is marked commissioned",
            0,
            65535,
        ),
    )
    heartbeat: HeartbeatOptions = field(
        default=HeartbeatOptions(), metadata=field_doc("heartbeat times")
    )
    abort_connection_option: int = field(
        default=od.ABORT_QUICK_STOP,
        metadata=field_doc(
            "0x6007 reaction to communication loss: 0 none, 1 fault, 2 disable "
            "voltage, 3 quick stop",
            -32768,
            32767,
        ),
    )
    quirks: Quirks = field(default=Quirks(), metadata=field_doc("vendor quirks"))
    homing: HomingParams = field(
        default=HomingParams(), metadata=field_doc("how the joint is referenced before tracking")
    )
    brake: BrakeParams | None = field(
        default=BrakeParams(),
        metadata=field_doc("the motor's holding brake, as the drive handles it; null: none"),
    )

    def resets_communication_before_fault_reset(self, error_code: int) -> bool:
        """Whether a fault of `error_code` (0x603F) needs NMT reset communication first."""
        return error_code in self.quirks.reset_communication_before_fault_reset
