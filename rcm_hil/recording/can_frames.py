"""Splitting a virtual-bus burst into one JSON message per CAN frame for ``/can/frames``.

The burst layout is `drivers.transport.burst_codec`'s; only the JSON form is made here.
"""

from dataclasses import dataclass

import orjson

from drivers.transport.burst_codec import (
    FLAG_ERROR,
    FLAG_EXTENDED,
    FLAG_REMOTE,
    decode_header,
    iter_frames,
)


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

    :raises BurstDecodeError: wrong magic, version or length.
    """
    header = decode_header(payload)
    first_seq, sender, sender_time = header.first_seq, header.sender, header.sender_time
    messages = tuple(
        orjson.dumps({
            "seq": first_seq + index, "t": sender_time, "channel": channel, "sender": sender,
            "id": arbitration_id, "extended": bool(flags & FLAG_EXTENDED),
            "remote": bool(flags & FLAG_REMOTE), "error": bool(flags & FLAG_ERROR), "dlc": dlc,
            "data": "" if flags & FLAG_REMOTE else data8[:dlc].hex(),
        })
        for index, (arbitration_id, flags, dlc, data8) in enumerate(iter_frames(payload))
    )
    return CanBurst(sender, first_seq, sender_time, messages)
