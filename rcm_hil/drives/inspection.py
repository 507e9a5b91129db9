"""What the drives on a bus are and in which state: `drives scan`, `status` and `identify`.

Everything here only reads (SDO uploads, heartbeats listened to): safe on any bus. The NMT state
comes from a drive's heartbeat; a drive whose heartbeat is off (0x1017 = 0) answers SDO, so it is
pre-operational or operational, and says no more.
"""

import time
from dataclasses import dataclass, field

from drivers.cia402 import objects as od
from drivers.cia402.states import decode_statusword
from drivers.codec import emcy_codes, sdo
from drivers.codec.emcy import REGISTER_BIT_NAMES
from drivers.codec.frame import FrameError
from drivers.master.errors import SdoError
from rcm_hil.drives.objects import Value, decode
from rcm_hil.drives.session import DriveBus

ALL_NODES = range(1, 128)
VENDORS = {0x000000FB: "maxon motor ag", 0x00000000: "none (not assigned by CiA)"}


def _nmt(bus: DriveBus, node: int) -> str | None:
    state = bus.states.get(node)
    return None if state is None else state.name.lower().replace("_", "-")


@dataclass(frozen=True, slots=True)
class Reading:
    """One object read: its value, or why there is none."""

    value: Value | None
    error: str | None = None

    def to_json(self) -> object:
        if self.error is not None:
            return {"error": self.error}
        return self.value.hex() if isinstance(self.value, bytes) else self.value


def read(bus: DriveBus, node: int, index: int, subindex: int, kind: str) -> Reading:
    """Read index:subindex of `node` as `kind`; a failure (abort, timeout) as its reason."""
    try:
        return Reading(decode(bus.sdo(node).upload(index, subindex), kind))
    except SdoError as failed:
        return Reading(None, failed.reason)
    except ValueError as bad:
        return Reading(None, str(bad))


@dataclass(frozen=True, slots=True)
class Found:
    """A node that answered the scan: its device type, NMT and CiA 402 state, identity."""

    node: int
    device_type: int
    nmt: str | None  # from its heartbeat; None: none heard
    statusword: Reading
    identity: tuple[Reading, Reading, Reading, Reading]  # 0x1018:1..4

    @property
    def state(self) -> str | None:
        return power_state(self.statusword)

    def to_json(self) -> dict[str, object]:
        vendor, product, revision, serial = (r.to_json() for r in self.identity)
        return {
            "node": self.node,
            "device_type": self.device_type,
            "nmt": self.nmt,
            "state": self.state,
            "statusword": self.statusword.to_json(),
            "vendor_id": vendor,
            "product_code": product,
            "revision": revision,
            "serial": serial,
        }


def scan(bus: DriveBus, nodes: range | list[int] = ALL_NODES, wait: float = 0.5) -> list[Found]:
    """The nodes that answer an SDO read of 0x1000 within `wait` s (all asked at once), with
    the NMT state of the heartbeats heard meanwhile, then each one's statusword and identity
    read; by node."""
    for node in nodes:
        bus.send(sdo.upload_request(node, od.DEVICE_TYPE, 0))
    answers: dict[int, int] = {}
    deadline = time.monotonic() + wait
    while (remaining := deadline - time.monotonic()) > 0:
        frame = bus.receive(remaining)
        if frame is None or not sdo.SDO_RESPONSE_BASE < frame.can_id <= sdo.SDO_RESPONSE_BASE + 127:
            continue
        try:
            response = sdo.decode_response(frame)
        except FrameError:
            continue
        if (
            isinstance(response, sdo.UploadExpedited)
            and response.index == od.DEVICE_TYPE
            and len(response.data) == 4
        ):
            answers[frame.can_id - sdo.SDO_RESPONSE_BASE] = int.from_bytes(response.data, "little")
    return [
        Found(
            n,
            answers[n],
            _nmt(bus, n),
            read(bus, n, od.STATUSWORD, 0, "u16"),
            tuple(read(bus, n, od.IDENTITY, sub, "u32") for sub in (1, 2, 3, 4)),
        )
        for n in sorted(answers)
    ]


@dataclass(frozen=True, slots=True)
class Identification:
    """What a drive says it is (0x1000, 0x1008, 0x1009, 0x100A, 0x1018)."""

    node: int
    device_type: Reading
    name: Reading
    hardware_version: Reading
    software_version: Reading
    vendor_id: Reading
    product_code: Reading
    revision: Reading
    serial: Reading

    @property
    def vendor(self) -> str | None:
        value = self.vendor_id.value
        return VENDORS.get(value) if isinstance(value, int) else None

    def to_json(self) -> dict[str, object]:
        return {
            "node": self.node,
            "device_type": self.device_type.to_json(),
            "name": self.name.to_json(),
            "hardware_version": self.hardware_version.to_json(),
            "software_version": self.software_version.to_json(),
            "vendor_id": self.vendor_id.to_json(),
            "vendor": self.vendor,
            "product_code": self.product_code.to_json(),
            "revision": self.revision.to_json(),
            "serial": self.serial.to_json(),
        }


def identify(bus: DriveBus, node: int) -> Identification:
    """The drive's identity; what it does not have is named by its abort's meaning."""
    return Identification(
        node,
        read(bus, node, od.DEVICE_TYPE, 0, "u32"),
        read(bus, node, od.DEVICE_NAME, 0, "str"),
        read(bus, node, 0x1009, 0, "str"),
        read(bus, node, 0x100A, 0, "str"),
        *(read(bus, node, od.IDENTITY, sub, "u32") for sub in (1, 2, 3, 4)),
    )


@dataclass(frozen=True, slots=True)
class Status:
    """A drive's state: NMT (heartbeat), CiA 402 (statusword), mode, errors, position."""

    node: int
    nmt: str | None
    statusword: Reading
    mode: Reading
    error_register: Reading
    error_code: Reading  # 0x603F, the last fault
    errors: Reading  # 0x1003 pre-defined error field: a tuple of u32 entries, newest first
    position: Reading
    identity: Identification
    emcys: tuple[str, ...] = field(default=())  # EMCYs heard meanwhile

    @property
    def state(self) -> str | None:
        return power_state(self.statusword)

    def to_json(self) -> dict[str, object]:
        return {
            "node": self.node,
            "nmt": self.nmt,
            "state": self.state,
            "statusword": self.statusword.to_json(),
            "mode": self.mode.to_json(),
            "error_register": self.error_register.to_json(),
            "error_register_bits": register_bits(self.error_register.value),
            "error_code": self.error_code.to_json(),
            "error_code_meaning": error_meaning(self.error_code.value),
            "errors": self.errors.to_json(),
            "position": self.position.to_json(),
            "identity": self.identity.to_json(),
            "emcys": list(self.emcys),
        }


def power_state(statusword: Reading) -> str | None:
    """The CiA 402 power state a statusword reading gives, None when there is none."""
    word = statusword.value
    decoded = decode_statusword(word) if isinstance(word, int) else None
    return decoded.value if decoded is not None else None


def register_bits(value: Value | None) -> list[str]:
    """The names of the bits set in an error register 0x1001."""
    if not isinstance(value, int):
        return []
    return [name for bit, name in REGISTER_BIT_NAMES.items() if value & bit]


def error_meaning(code: Value | None) -> str | None:
    """An error code's meaning (0x603F, an EMCY's), None for none (0)."""
    return emcy_codes.describe(code) if isinstance(code, int) and code else None


def _error_field(bus: DriveBus, node: int) -> Reading:
    count = read(bus, node, od.PREDEFINED_ERROR_FIELD, 0, "u8")
    if count.error is not None or not isinstance(count.value, int):
        return count
    entries = [
        read(bus, node, od.PREDEFINED_ERROR_FIELD, sub, "u32") for sub in range(1, count.value + 1)
    ]
    failed = next((e for e in entries if e.error is not None), None)
    return failed or Reading(tuple(e.value for e in entries))


def status(bus: DriveBus, node: int) -> Status:
    """The state of `node` now (heartbeats heard so far give its NMT state)."""
    return Status(
        node,
        _nmt(bus, node),
        read(bus, node, od.STATUSWORD, 0, "u16"),
        read(bus, node, od.MODES_OF_OPERATION_DISPLAY, 0, "i8"),
        read(bus, node, od.ERROR_REGISTER, 0, "u8"),
        read(bus, node, od.ERROR_CODE, 0, "u16"),
        _error_field(bus, node),
        read(bus, node, od.POSITION_ACTUAL, 0, "i32"),
        identify(bus, node),
        tuple(f"node {n}: {e.describe()}" for n, e in bus.emcys if n == node),
    )
