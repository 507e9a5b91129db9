"""SDO expedited and segmented transfer frames (CiA 301 §7.2.4.3); abort codes: `sdo_abort`.

Request frames go client → server on 0x600 + node, responses server → client on 0x580 + node.
Every frame is 8 bytes. Block transfer is not spoken: a server answers it with abort 0x05040001
(`sdo_abort.UNKNOWN_COMMAND`).
"""

import struct
from dataclasses import dataclass

from drivers.codec import sdo_abort
from drivers.codec.frame import Frame, FrameError

SDO_REQUEST_BASE = 0x600
SDO_RESPONSE_BASE = 0x580
EXPEDITED_MAX = 4
SEGMENT_MAX = 7

_HEAD = struct.Struct("<BHB")
_HEAD_U32 = struct.Struct("<BHBI")


# --- the messages, as values -------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class InitiateUpload:
    """Client asks to read index:subindex."""

    index: int
    subindex: int


@dataclass(frozen=True, slots=True)
class InitiateDownload:
    """Client writes index:subindex: `data` when expedited, else the announced `size` (or None)."""

    index: int
    subindex: int
    data: bytes | None
    size: int | None


@dataclass(frozen=True, slots=True)
class UploadExpedited:
    """Server answers a read with up to 4 bytes inline."""

    index: int
    subindex: int
    data: bytes


@dataclass(frozen=True, slots=True)
class UploadSegmented:
    """Server starts a segmented read of `size` bytes (None when it does not say)."""

    index: int
    subindex: int
    size: int | None


@dataclass(frozen=True, slots=True)
class DownloadAck:
    """Server confirms an initiate download."""

    index: int
    subindex: int


@dataclass(frozen=True, slots=True)
class Segment:
    """A data segment, either way: toggle bit, 0..7 bytes, last-segment flag."""

    toggle: int
    data: bytes
    last: bool


@dataclass(frozen=True, slots=True)
class SegmentRequest:
    """Client asks for the next upload segment."""

    toggle: int


@dataclass(frozen=True, slots=True)
class SegmentAck:
    """Server confirms a download segment."""

    toggle: int


@dataclass(frozen=True, slots=True)
class BlockTransfer:
    """A block transfer command, which this stack does not speak."""

    command: int


@dataclass(frozen=True, slots=True)
class Abort:
    """Either side aborts the transfer of index:subindex with an abort code."""

    index: int
    subindex: int
    code: int

    def describe(self) -> str:
        where = f"0x{self.index:04X}:{self.subindex:02X}"
        return f"SDO abort 0x{self.code:08X} ({sdo_abort.describe(self.code)}) on {where}"


SdoRequest = InitiateUpload | InitiateDownload | Segment | SegmentRequest | BlockTransfer | Abort
SdoResponse = UploadExpedited | UploadSegmented | DownloadAck | Segment | SegmentAck | Abort


# --- encoding ----------------------------------------------------------------------------


def _pad(payload: bytes) -> bytes:
    return payload + bytes(8 - len(payload))


def upload_request(node: int, index: int, subindex: int) -> Frame:
    """Initiate upload request, command 0x40."""
    return Frame(SDO_REQUEST_BASE + node, _pad(_HEAD.pack(0x40, index, subindex)))


def download_request(node: int, index: int, subindex: int, data: bytes) -> Frame:
    """Initiate download: expedited with size for ≤ 4 bytes (0x2F/0x2B/0x27/0x23), else
    segmented with the size in bytes 4..7 (0x21)."""
    if len(data) <= EXPEDITED_MAX:
        if not data:
            raise ValueError("an SDO download carries at least one byte")
        command = 0x23 | ((EXPEDITED_MAX - len(data)) << 2)
        return Frame(SDO_REQUEST_BASE + node, _pad(_HEAD.pack(command, index, subindex) + data))
    return Frame(SDO_REQUEST_BASE + node, _HEAD_U32.pack(0x21, index, subindex, len(data)))


def _segment(cob_id: int, command_base: int, toggle: int, data: bytes, last: bool) -> Frame:
    if len(data) > SEGMENT_MAX:
        raise ValueError(f"an SDO segment carries at most 7 bytes, got {len(data)}")
    command = command_base | (toggle & 1) << 4 | (SEGMENT_MAX - len(data)) << 1 | int(last)
    return Frame(cob_id, _pad(bytes((command,)) + data))


def download_segment(node: int, toggle: int, data: bytes, last: bool) -> Frame:
    """Download segment request (client command specifier 0)."""
    return _segment(SDO_REQUEST_BASE + node, 0x00, toggle, data, last)


def segment_request(node: int, toggle: int) -> Frame:
    """Upload segment request (client command specifier 3): 0x60 or 0x70."""
    return Frame(SDO_REQUEST_BASE + node, _pad(bytes((0x60 | (toggle & 1) << 4,))))


def upload_expedited(node: int, index: int, subindex: int, data: bytes) -> Frame:
    """Expedited upload response with size: 0x4F/0x4B/0x47/0x43 for 1/2/3/4 bytes."""
    if not 1 <= len(data) <= EXPEDITED_MAX:
        raise ValueError(f"an expedited upload carries 1..4 bytes, got {len(data)}")
    command = 0x43 | ((EXPEDITED_MAX - len(data)) << 2)
    return Frame(SDO_RESPONSE_BASE + node, _pad(_HEAD.pack(command, index, subindex) + data))


def upload_segmented(node: int, index: int, subindex: int, size: int) -> Frame:
    """Initiate upload response for a segmented transfer, size indicated (0x41)."""
    return Frame(SDO_RESPONSE_BASE + node, _HEAD_U32.pack(0x41, index, subindex, size))


def upload_segment(node: int, toggle: int, data: bytes, last: bool) -> Frame:
    """Upload segment response (server command specifier 0)."""
    return _segment(SDO_RESPONSE_BASE + node, 0x00, toggle, data, last)


def download_ack(node: int, index: int, subindex: int) -> Frame:
    """Initiate download response (0x60)."""
    return Frame(SDO_RESPONSE_BASE + node, _pad(_HEAD.pack(0x60, index, subindex)))


def segment_ack(node: int, toggle: int) -> Frame:
    """Download segment response (server command specifier 1): 0x20 or 0x30."""
    return Frame(SDO_RESPONSE_BASE + node, _pad(bytes((0x20 | (toggle & 1) << 4,))))


def abort(node: int, index: int, subindex: int, code: int, *, from_server: bool = True) -> Frame:
    """Abort transfer (command 0x80) with a u32 abort code."""
    base = SDO_RESPONSE_BASE if from_server else SDO_REQUEST_BASE
    return Frame(base + node, _HEAD_U32.pack(0x80, index, subindex, code))


# --- decoding ----------------------------------------------------------------------------


def _check(frame: Frame) -> int:
    if len(frame.data) != 8:
        raise FrameError(frame, "an SDO frame has 8 bytes")
    return frame.data[0]


def _head(frame: Frame) -> tuple[int, int]:
    _, index, subindex = _HEAD.unpack_from(frame.data)
    return index, subindex


def _decode_segment(frame: Frame, command: int) -> Segment:
    unused = (command >> 1) & 0x7
    return Segment((command >> 4) & 1, frame.data[1 : 8 - unused], bool(command & 1))


def _decode_abort(frame: Frame) -> Abort:
    _, index, subindex, code = _HEAD_U32.unpack(frame.data)
    return Abort(index, subindex, code)


def _expedited_data(frame: Frame, command: int) -> bytes:
    # s = 1: n says how many of bytes 4..7 carry no data; s = 0: size unspecified, all 4.
    unused = (command >> 2) & 0x3 if command & 0x1 else 0
    return frame.data[4 : 8 - unused]


def decode_request(frame: Frame) -> SdoRequest:
    """A client → server SDO frame as a value."""
    command = _check(frame)
    ccs = command >> 5
    if ccs == 2:
        return InitiateUpload(*_head(frame))
    if ccs == 1:
        index, subindex = _head(frame)
        if command & 0x2:
            return InitiateDownload(index, subindex, _expedited_data(frame, command), None)
        size = _HEAD_U32.unpack(frame.data)[3] if command & 0x1 else None
        return InitiateDownload(index, subindex, None, size)
    if ccs == 0:
        return _decode_segment(frame, command)
    if ccs == 3:
        return SegmentRequest((command >> 4) & 1)
    if ccs == 4:
        return _decode_abort(frame)
    if ccs in (5, 6):
        return BlockTransfer(command)
    raise FrameError(frame, f"SDO client command specifier {ccs} not valid")


def decode_response(frame: Frame) -> SdoResponse:
    """A server → client SDO frame as a value."""
    command = _check(frame)
    scs = command >> 5
    if scs == 2:
        index, subindex = _head(frame)
        if command & 0x2:
            return UploadExpedited(index, subindex, _expedited_data(frame, command))
        size = _HEAD_U32.unpack(frame.data)[3] if command & 0x1 else None
        return UploadSegmented(index, subindex, size)
    if scs == 3:
        return DownloadAck(*_head(frame))
    if scs == 0:
        return _decode_segment(frame, command)
    if scs == 1:
        return SegmentAck((command >> 4) & 1)
    if scs == 4:
        return _decode_abort(frame)
    raise FrameError(frame, f"SDO server command specifier {scs} not valid")
