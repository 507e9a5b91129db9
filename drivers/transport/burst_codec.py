"""Binary encoding of a burst of classical CAN frames into one payload of the virtual bus.

Layout, little endian (``struct``):

- header, 32 bytes: magic ``0xCA`` (u8), version ``2`` (u8), frame count (u16), sender id
  (u64, random per bus), sequence number of the first frame (u64, per sender, +1 per frame),
  sender time (f64, ``time.time()`` seconds when the burst was sent), cycle marker (u32: 0, or
  the number of SYNCs the sender has handled, sent by a lockstep emulator with its answer to
  each SYNC so that the master knows the answer is complete: docs/architecture.md §7; no CAN frame,
  and on no real wire);
- then per frame, 14 bytes: arbitration id (u32), flags (u8: bit 0 extended id, bit 1 remote,
  bit 2 error frame), dlc (u8), data (8 bytes, zero padded).

Fixed-size frame records let the receiver walk a burst with one ``struct.iter_unpack`` instead
of parsing lengths in Python. Sequence numbers count frames, not bursts, so a receiver can tell
how many frames a gap lost.
"""

import struct
from collections.abc import Iterable, Iterator, Sequence
from typing import NamedTuple

import can

MAGIC = 0xCA
VERSION = 2
HEADER = struct.Struct("<BBHQQdI")
FRAME = struct.Struct("<IBB8s")
_unpack_header = HEADER.unpack_from
_SENDER_TIME = struct.Struct("<d")
_SENDER_TIME_OFFSET = 20  # magic, version, count, sender, first seq: 1 + 1 + 2 + 8 + 8 bytes
MAX_FRAMES_PER_BURST = 0xFFFF

FLAG_EXTENDED = 0x01
FLAG_REMOTE = 0x02
FLAG_ERROR = 0x04
#: Never in a frame record: marks the cycle marker of a burst where a receiver hands frames on
#: as (id, flags, data) tuples (:meth:`drivers.transport.virtual_bus.VirtualCanBus.recv_raw`).
FLAG_MARKER = 0x80

_MAX_STANDARD_ID = 0x7FF
_MAX_EXTENDED_ID = 0x1FFFFFFF


class BurstDecodeError(ValueError):
    """A payload that is not a burst of this codec's version."""


class BurstHeader(NamedTuple):
    """What a burst says about its sender (ids, sequence and sender time in s). A NamedTuple:
    one is made for every payload received."""

    sender: int
    first_seq: int
    count: int
    sender_time: float
    marker: int = 0


def check_frame(msg: can.Message) -> None:
    """Refuse what classical CAN cannot carry, naming the problem.

    :raises ValueError: CAN FD, more than 8 data bytes, or an id beyond its format.
    """
    if msg.is_fd:
        raise ValueError("CAN FD frames are not supported: the virtual bus is classical CAN")
    if len(msg.data) > 8 or not 0 <= msg.dlc <= 8:
        raise ValueError(
            f"classical CAN carries 0..8 data bytes, got dlc {msg.dlc}, {len(msg.data)} bytes"
        )
    # An error frame's "id" is its error class (SocketCAN CAN_ERR_MASK), not a wire id.
    wide = msg.is_extended_id or msg.is_error_frame
    limit = _MAX_EXTENDED_ID if wide else _MAX_STANDARD_ID
    if not 0 <= msg.arbitration_id <= limit:
        kind = "29-bit" if wide else "11-bit"
        raise ValueError(f"arbitration id 0x{msg.arbitration_id:X} does not fit a {kind} id")


def encode_burst(
    sender: int, first_seq: int, sender_time: float, frames: Sequence[can.Message], marker: int = 0
) -> bytes:
    """Encode ``frames`` (already checked with :func:`check_frame`) as one payload.

    :param sender: sender id (u64).
    :param first_seq: sequence number of ``frames[0]`` (u64).
    :param sender_time: send time, s since the epoch.
    :param marker: cycle marker (u32), 0 for none.
    """
    return _pack(
        sender,
        first_seq,
        sender_time,
        marker,
        len(frames),
        (
            (
                msg.arbitration_id,
                (FLAG_EXTENDED if msg.is_extended_id else 0)
                | (FLAG_REMOTE if msg.is_remote_frame else 0)
                | (FLAG_ERROR if msg.is_error_frame else 0),
                msg.dlc,
                msg.data,
            )
            for msg in frames
        ),
    )


def encode_data_frames(
    sender: int,
    first_seq: int,
    sender_time: float,
    frames: Sequence[tuple[int, bytes]],
    marker: int = 0,
) -> bytes:
    """Encode 11-bit data frames ``(can_id, data)`` as one payload, without `can.Message`
    objects: the bench's own hot path. The caller checks ids (0..0x7FF) and lengths (0..8).

    :param sender: sender id (u64).
    :param first_seq: sequence number of ``frames[0]`` (u64).
    :param sender_time: send time, s since the epoch.
    :param marker: cycle marker (u32), 0 for none.
    """
    return _pack(
        sender,
        first_seq,
        sender_time,
        marker,
        len(frames),
        ((can_id, 0, len(data), data) for can_id, data in frames),
    )


def encode_records(
    sender: int,
    first_seq: int,
    sender_time: float,
    records: Sequence[tuple[int, int, int, bytes]],
    marker: int = 0,
) -> bytes:
    """Encode frame records ``(arbitration_id, flags, dlc, data)`` as one payload: frames as
    :func:`iter_frames` gives them back (a recording's, error and remote frames included),
    without `can.Message` objects. The caller checks ids, flags and lengths.

    :param sender: sender id (u64).
    :param first_seq: sequence number of ``records[0]`` (u64).
    :param sender_time: send time, s since the epoch.
    :param marker: cycle marker (u32), 0 for none.
    """
    return _pack(sender, first_seq, sender_time, marker, len(records), records)


def _pack(
    sender: int,
    first_seq: int,
    sender_time: float,
    marker: int,
    count: int,
    records: Iterable[tuple[int, int, int, bytes]],
) -> bytes:
    """The payload of ``count`` frame records ``(id, flags, dlc, data)`` behind its header."""
    if count > MAX_FRAMES_PER_BURST:
        raise ValueError(f"a burst holds at most {MAX_FRAMES_PER_BURST} frames, got {count}")
    buf = bytearray(HEADER.size + FRAME.size * count)
    HEADER.pack_into(buf, 0, MAGIC, VERSION, count, sender, first_seq, sender_time, marker)
    offset = HEADER.size
    pack_into = FRAME.pack_into
    for arbitration_id, flags, dlc, data in records:
        pack_into(buf, offset, arbitration_id, flags, dlc, data)
        offset += FRAME.size
    return bytes(buf)


def decode_header(payload: bytes) -> BurstHeader:
    """The header of a burst payload.

    :raises BurstDecodeError: wrong magic or version, or a length that does not match the count.
    """
    try:
        magic, version, count, sender, first_seq, sender_time, marker = _unpack_header(payload)
    except struct.error:
        raise BurstDecodeError(
            f"payload of {len(payload)} bytes is shorter than a header"
        ) from None
    if magic != MAGIC or version != VERSION:
        raise BurstDecodeError(
            f"not a version-{VERSION} burst (magic 0x{magic:02X}, version {version})"
        )
    if len(payload) != HEADER.size + FRAME.size * count:
        raise BurstDecodeError(
            f"{count} frames need {HEADER.size + FRAME.size * count} bytes, "
            f"payload has {len(payload)}"
        )
    return BurstHeader(sender, first_seq, count, sender_time, marker)


def sender_time_of(payload: bytes) -> float:
    """A payload's sender time (s since the epoch) without checking it; 0.0 for one too short
    to hold a header (its decoding will say what is wrong with it)."""
    if len(payload) < HEADER.size:
        return 0.0
    return _SENDER_TIME.unpack_from(payload, _SENDER_TIME_OFFSET)[0]


def iter_frames(payload: bytes) -> Iterator[tuple[int, int, int, bytes]]:
    """The raw frame records of a payload whose header was decoded, in send order.

    Yields ``(arbitration_id, flags, dlc, data8)``; ``data8`` is zero padded to 8 bytes, the
    frame's data is ``data8[:dlc]`` unless the frame is a remote frame (no data).
    """
    return FRAME.iter_unpack(memoryview(payload)[HEADER.size :])
