"""Synthetic recordings shaped like the bench's, written with the mcap library alone (no project
code), so that tests know every value in them.

A run is a mapping topic → list of JSON objects (each with ``seq`` and ``t``), plus metadata
records; channels get the bench's schema names so the loader takes the file for a bench run.
"""

import json
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from mcap.writer import CompressionType, Writer

PERIOD = 0.001  # s
SCHEMA_NAMES = {
    "/controller/state": "rcm_hil.ControllerState",
    "/plant/truth": "rcm_hil.PlantTruth",
    "/can/frames": "rcm_hil.CanFrame",
    "/events": "foxglove.Log",
}


def run_metadata(
    controller: str = "fsmcc", duration: float = 2.0, bitrate: int = 1_000_000
) -> dict[str, dict[str, str]]:
    """The ``run`` record of a synthetic lockstep run and its end-of-run counts."""
    config = {
        "duration": duration,
        "clock": {"mode": "lockstep", "period": PERIOD},
        "controller": {"type": controller},
        "trajectory": {"type": "synthetic"},
        "bus": {"bitrate": bitrate},
    }
    return {
        "run": {
            "run_id": "synthetic-1",
            "clock": "lockstep",
            "config": json.dumps(config),
            "git_commit": "0" * 40,
            "git_dirty": "false",
        }
    }


def end_counts(topics: Mapping[str, Sequence[dict]]) -> dict[str, dict[str, str]]:
    """``run.end.controller``: what a publisher says it sent, for every topic but the frames."""
    return {
        "run.end.controller": {
            topic: str(len(messages))
            for topic, messages in topics.items()
            if topic != "/can/frames"
        }
    }


def write_mcap(
    path: Path,
    topics: Mapping[str, Sequence[dict]],
    metadata: Mapping[str, Mapping[str, str]],
    end_metadata: Mapping[str, Mapping[str, str]] | None = None,
    chunk_size: int = 1 << 20,
    schema_names: Mapping[str, str] = SCHEMA_NAMES,
) -> Path:
    """Write ``metadata`` (the run's, as the bench does before its first cycle), the messages
    in bench-time order, then ``end_metadata`` (``end_counts(topics)`` when not given)."""
    with open(path, "wb") as stream:
        writer = Writer(stream, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        writer.start(profile="", library="synthetic test run")
        for name, data in metadata.items():
            writer.add_metadata(name=name, data=dict(data))
        channels = {}
        for topic in topics:
            name = schema_names.get(topic)
            schema = (
                0
                if name is None
                else writer.register_schema(
                    name=name, encoding="jsonschema", data=b'{"type": "object"}'
                )
            )
            channels[topic] = writer.register_channel(
                topic=topic, message_encoding="json", schema_id=schema
            )
        ordered = sorted(
            (
                (m["t"], n, topic, m)
                for topic, messages in topics.items()
                for n, m in enumerate(messages)
            ),
            key=lambda item: item[:2],
        )
        for t, n, topic, message in ordered:
            log_time = 1_700_000_000_000_000_000 + round(t * 1e9)
            writer.add_message(
                channel_id=channels[topic],
                log_time=log_time,
                data=json.dumps(message).encode(),
                publish_time=log_time,
                sequence=n,
            )
        for name, data in (end_counts(topics) if end_metadata is None else end_metadata).items():
            writer.add_metadata(name=name, data=dict(data))
        writer.finish()
    return path


def states(
    t: np.ndarray,
    q: np.ndarray,
    q_ref: np.ndarray,
    tau: np.ndarray,
    dq: np.ndarray | None = None,
    dq_ref: np.ndarray | None = None,
    f_hat: np.ndarray | None = None,
    latency: Sequence[float | None] | None = None,
    late: Sequence[bool] | None = None,
    period: Sequence[float] | None = None,
    approach: Sequence[bool] | None = None,
    tau_actual: np.ndarray | None = None,
) -> list[dict]:
    """``/controller/state`` messages of the given (N, 3) arrays (zeros where not given;
    without ``tau_actual`` the messages have no such field, as recordings before it);
    ``approach``: the cycles flagged as the approach move (none when not given)."""
    n = len(t)
    zeros = np.zeros((n, 3))
    dq = zeros if dq is None else dq
    dq_ref = zeros if dq_ref is None else dq_ref
    return [
        {
            **({} if tau_actual is None else {"tau_actual": tau_actual[k].tolist()}),
            "seq": k,
            "t": float(t[k]),
            "q_ref": q_ref[k].tolist(),
            "dq_ref": dq_ref[k].tolist(),
            "q": q[k].tolist(),
            "dq": dq[k].tolist(),
            "e": (q[k] - q_ref[k]).tolist(),
            "s": zeros[k].tolist(),
            "tau": tau[k].tolist(),
            "f_hat": None if f_hat is None else f_hat[k].tolist(),
            "theta": None if f_hat is None else [[0.0] * 5, [0.0] * 5],
            "period": PERIOD if period is None else period[k],
            "latency": 2e-4 if latency is None else latency[k],
            "compute": 1e-5,
            "late": False if late is None else late[k],
            "approach": False if approach is None else approach[k],
        }
        for k in range(n)
    ]
