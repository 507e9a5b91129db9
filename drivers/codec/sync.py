"""SYNC (CiA 301 §7.2.5)."""

from drivers.codec.frame import Frame, FrameError

SYNC_COB_ID = 0x080
_SYNC = Frame(SYNC_COB_ID, b"")


def encode_sync(counter: int | None = None) -> Frame:
    """SYNC without data, or with the optional 1-byte counter (1..240)."""
    if counter is None:
        return _SYNC
    if not 1 <= counter <= 240:
        raise ValueError(f"SYNC counter {counter} outside 1..240")
    return Frame(SYNC_COB_ID, bytes((counter,)))


def decode_sync(frame: Frame) -> int | None:
    """The counter of a SYNC frame, None when it has none."""
    if len(frame.data) > 1:
        raise FrameError(frame, "SYNC carries 0 or 1 byte")
    return frame.data[0] if frame.data else None
