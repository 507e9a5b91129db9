"""Client-side helpers for the sans-IO firmware tests: a drive, SDO reads and writes as frames."""

from drivers.codec import sdo
from drivers.codec.frame import Frame
from drivers.codec.nmt import NmtCommand, encode_nmt
from drivers.codec.sync import encode_sync
from plant_emulator.firmware.drive import AxisSensors, EmulatedDrive
from plant_emulator.firmware.params import DriveParams

NODE = 5
AT_REST = AxisSensors(encoder_counts=0, motor_velocity=0.0, motor_torque=0.0)
SYNC = encode_sync()


def booted_drive(**overrides: object) -> EmulatedDrive:
    """Node 5 (200 mN·m rated) after its boot-up, in pre-operational; without a holding brake
    unless `brake` is given (test_firmware_brake.py has the drive with one)."""
    overrides.setdefault("brake", None)
    params = DriveParams(node=NODE, rated_torque_mnm=200, **overrides)
    drive = EmulatedDrive(params)
    drive.poll(0.0)
    return drive


def sdo_response(drive: EmulatedDrive, request: Frame, now: float = 0.0) -> sdo.SdoResponse:
    """The one SDO response the drive sends to `request`."""
    responses = [f for f in drive.on_frame(request, now) if f.can_id == 0x580 + drive.node]
    assert len(responses) == 1, responses
    return sdo.decode_response(responses[0])


def write(drive: EmulatedDrive, index: int, subindex: int, data: bytes) -> int | None:
    """Expedited SDO download; None when confirmed, else the abort code."""
    response = sdo_response(drive, sdo.download_request(drive.node, index, subindex, data))
    if isinstance(response, sdo.Abort):
        return response.code
    assert response == sdo.DownloadAck(index, subindex)
    return None


def write_u32(drive: EmulatedDrive, index: int, subindex: int, value: int) -> int | None:
    return write(drive, index, subindex, value.to_bytes(4, "little"))


def write_u16(drive: EmulatedDrive, index: int, subindex: int, value: int) -> int | None:
    return write(drive, index, subindex, value.to_bytes(2, "little", signed=value < 0))


def write_u8(drive: EmulatedDrive, index: int, subindex: int, value: int) -> int | None:
    return write(drive, index, subindex, value.to_bytes(1, "little", signed=value < 0))


def nmt(drive: EmulatedDrive, command: NmtCommand, now: float = 0.0) -> list[Frame]:
    return drive.on_frame(encode_nmt(command, drive.node), now)


def statusword(drive: EmulatedDrive) -> int:
    return int(drive.od.get(0x6041))


def remap_bench_pdos(drive: EmulatedDrive) -> None:
    """The bench's mapping (docs/architecture.md §3): RPDO1 controlword + target torque, TPDO1
    position + velocity, TPDO2 statusword + torque actual; RPDO1 and TPDO1 on every SYNC."""
    node = drive.node
    plan = (
        (0x1400, 0x1600, 0x200 + node, (0x60400010, 0x60710010), 1),
        (0x1800, 0x1A00, 0x180 + node, (0x60640020, 0x606C0020), 1),
        (0x1801, 0x1A01, 0x280 + node, (0x60410010, 0x60770010), 255),
    )
    for comm, mapping, cob_id, entries, kind in plan:
        assert write_u32(drive, comm, 1, cob_id | 1 << 31) is None
        assert write_u8(drive, mapping, 0, 0) is None
        for sub, entry in enumerate(entries, start=1):
            assert write_u32(drive, mapping, sub, entry) is None
        assert write_u8(drive, mapping, 0, len(entries)) is None
        assert write_u8(drive, comm, 2, kind) is None
        assert write_u32(drive, comm, 1, cob_id) is None


def enable(drive: EmulatedDrive, now: float = 0.0) -> None:
    """Mode CST, then shutdown → switch on → enable operation over SDO."""
    assert write_u8(drive, 0x6060, 0, 10) is None
    for controlword in (0x06, 0x07, 0x0F):
        assert write_u16(drive, 0x6040, 0, controlword) is None
    assert statusword(drive) & 0x6F == 0x27
    drive.poll(now)


def rpdo1(drive: EmulatedDrive, controlword: int, torque_permille: int) -> Frame:
    return Frame(
        0x200 + drive.node,
        controlword.to_bytes(2, "little") + torque_permille.to_bytes(2, "little", signed=True),
    )
