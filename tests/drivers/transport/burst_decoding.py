"""A whole burst payload as python-can messages, for tests that compare what went into a burst
with what comes out (test code only: the bus's receive path filters the frame records of
drivers.transport.burst_codec.iter_frames before it builds any message)."""

import can

from drivers.transport.burst_codec import (
    FLAG_ERROR,
    FLAG_EXTENDED,
    FLAG_REMOTE,
    BurstHeader,
    decode_header,
    iter_frames,
)


def decode_burst(payload: bytes) -> tuple[BurstHeader, list[can.Message]]:
    """Decode a whole payload into python-can messages stamped with the sender time (s since
    the epoch), from the codec's decode_header and iter_frames as the bus's receive path uses
    them."""
    header = decode_header(payload)
    messages = [
        can.Message(
            timestamp=header.sender_time,
            arbitration_id=arbitration_id,
            is_extended_id=bool(flags & FLAG_EXTENDED),
            is_remote_frame=bool(flags & FLAG_REMOTE),
            is_error_frame=bool(flags & FLAG_ERROR),
            dlc=dlc,
            data=b"" if flags & FLAG_REMOTE else data8[:dlc],
        )
        for arbitration_id, flags, dlc, data8 in iter_frames(payload)
    ]
    return header, messages
