"""CAN figures of a run from the frames recorded on ``/can/frames``: frames, measured bus load,
frames lost, dropped and in error."""

from collections.abc import Mapping

import numpy as np

from drivers.codec.emcy import EMCY_BASE
from drivers.codec.frame import NODE_ID_MASK
from drivers.codec.sync import SYNC_COB_ID
from drivers.transport.wire import ERROR_FRAME_BITS, MAX_CLASSICAL_DLC, frame_bits
from rcm_hil.analysis.metric_table import Metric
from rcm_hil.recording.loader import TopicArrays

_EMCY_IDS = (EMCY_BASE + 1, EMCY_BASE + NODE_ID_MASK)  # EMCY of nodes 1 … 127


_FIELD_KINDS = {"t": "f", "id": "iu", "dlc": "iu", "extended": "b", "remote": "b", "error": "b"}


def frames_usable(frames: TopicArrays) -> bool:
    """Whether ``frames`` has every field the CAN figures read, of numbers and booleans."""
    return all(
        name in frames and frames[name].dtype.kind in kinds and frames[name].ndim == 1
        for name, kinds in _FIELD_KINDS.items()
    )


def wire_bits(frames: TopicArrays) -> np.ndarray:
    """Bits each frame took on the wire, worst-case stuffing, interframe space included."""
    # classical CAN has at most 8 data bytes: a larger dlc counts as 8, as on the wire
    shapes = np.stack(
        [np.clip(frames["dlc"], 0, MAX_CLASSICAL_DLC), frames["extended"], frames["remote"]], axis=1
    ).astype(np.int64)
    distinct, which = np.unique(shapes, axis=0, return_inverse=True)
    bits = np.array(
        [
            frame_bits(dlc, extended=bool(extended), remote=bool(remote))
            for dlc, extended, remote in distinct.tolist()
        ],
        dtype=np.int64,
    )
    out = bits[which.ravel()]
    out[frames["error"]] = ERROR_FRAME_BITS
    return out


def can_metrics(
    frames: TopicArrays,
    period: float,
    bitrate: float | None,
    lost: int,
    injected: Mapping[str, Mapping[str, int]],
) -> list[Metric]:
    """Frames of the recording; ``period``: control period (s); ``bitrate``: the bus's (bit/s,
    ``None`` when not known: no bus load); ``lost``: frames the recording lacks (gaps in the
    senders' sequence numbers); ``injected``: faults injected per side and kind."""
    n = len(frames)
    t = frames["t"]
    span = float(t.max() - t.min()) + period if n else 0.0  # bench time the frames cover, s
    error = frames["error"]
    ids = frames["id"]
    data_frames = ~error & ~frames["extended"]
    metrics = [
        Metric("can_frames", "can", "CAN frames recorded", "frames", float(n)),
        Metric(
            "can_frame_rate",
            "can",
            "CAN frames per second of bench time",
            "frames/s",
            n / span if span else 0.0,
        ),
    ]
    if bitrate:
        metrics.append(
            Metric(
                "can_bus_load",
                "can",
                "bus load measured (worst-case stuffing)",
                "fraction",
                float(wire_bits(frames).sum()) / (bitrate * span),
            )
        )
    metrics += [
        Metric(
            "can_sync_frames",
            "can",
            "SYNC frames",
            "frames",
            float(np.count_nonzero(data_frames & (ids == SYNC_COB_ID))),
        ),
        Metric(
            "can_emcy_frames",
            "can",
            "EMCY frames",
            "frames",
            float(np.count_nonzero(data_frames & (ids >= _EMCY_IDS[0]) & (ids <= _EMCY_IDS[1]))),
        ),
        Metric("can_error_frames", "can", "error frames", "frames", float(np.count_nonzero(error))),
        Metric(
            "can_frames_lost", "can", "frames missing from the recording", "frames", float(lost)
        ),
        Metric(
            "can_frames_dropped",
            "can",
            "frames dropped by injected faults",
            "frames",
            float(sum(kinds.get("drop", 0) for kinds in injected.values())),
        ),
    ]
    return metrics
