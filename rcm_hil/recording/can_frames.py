"""Splitting a virtual-bus burst into one JSON message per CAN frame for ``/can/frames``.

The burst layout is the one of ``drivers.transport.burst_codec`` (version 1): a 28-byte header
``<BBHQQd`` (magic 0xCA, version, frame count, sender id, sequence number of the first frame,
sender time in s since the epoch), then 14 bytes ``<IBB8s`` per frame (arbitration id, flags:
bit 0 extended, bit 1 remote, bit 2 error frame; dlc; data zero padded to 8 bytes).

That module imports python-can, which the bench application may not import (an import-linter
contract), so the layout is read here, in this one place; a test checks it against the codec's
own encoder.
"""

import struct
from dataclasses import dataclass

import orjson

_HEADER = struct.Struct("<BBHQQd")
_FRAME = struct.Struct("<IBB8s")
_MAGIC = 0xCA
_VERSION = 1
_EXTENDED, _REMOTE, _ERROR = 0x01, 0x02, 0x04


class BurstError(ValueError):
    """A payload that is not a version-1 burst of the virtual bus."""


@dataclass(frozen=True, slots=True)
class CanBurst:
    """A decoded burst: sender id, first frame's sequence number, sender time (s since epoch)
    and one encoded ``/can/frames`` JSON message per frame, in send order."""

    sender: int
    first_seq: int
    sender_time: float
    messages: tuple[bytes, ...]


def split_burst(channel: str, payload: bytes) -> CanBurst:
    """Decode ``payload`` received on CAN channel ``channel``.

    :raises BurstError: wrong magic, version or length.
    """
    if len(payload) < _HEADER.size:
        raise BurstError(f"payload of {len(payload)} bytes is shorter than a burst header")
    magic, version, count, sender, first_seq, sender_time = _HEADER.unpack_from(payload)
    if magic != _MAGIC or version != _VERSION:
        raise BurstError(f"not a version-{_VERSION} burst (magic 0x{magic:02X}, "
                         f"version {version})")
    if len(payload) != _HEADER.size + _FRAME.size * count:
        raise BurstError(f"{count} frames need {_HEADER.size + _FRAME.size * count} bytes, "
                         f"payload has {len(payload)}")
    messages = tuple(
        orjson.dumps({
            "seq": first_seq + index, "t": sender_time, "channel": channel, "sender": sender,
            "id": arbitration_id, "extended": bool(flags & _EXTENDED),
            "remote": bool(flags & _REMOTE), "error": bool(flags & _ERROR), "dlc": dlc,
            "data": "" if flags & _REMOTE else data8[:dlc].hex(),
        })
        for index, (arbitration_id, flags, dlc, data8)
        in enumerate(_FRAME.iter_unpack(memoryview(payload)[_HEADER.size:]))
    )
    return CanBurst(sender, first_seq, sender_time, messages)
