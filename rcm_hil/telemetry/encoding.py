"""JSON encoding of telemetry messages: the bench's wire format on Zenoh and in the MCAP.

One function per topic builds the message object by hand (faster than ``dataclasses.asdict``,
which deep-copies) and orjson serialises it: about 10× faster than the standard ``json`` for a
``/controller/state`` message (see ``benchmarks/recorder.py``). Every message starts with its
per-topic sequence number ``seq`` and the bench time ``t`` (s); the field names and types are
the ones :mod:`rcm_hil.recording.schemas` declares.
"""

from collections.abc import Mapping

import orjson

from rcm_hil.telemetry.messages import (
    LOG_LEVELS,
    ControllerState,
    DriveStatus,
    Event,
    PlantTruth,
)

_NS_PER_S = 1_000_000_000


def encode_controller_state(seq: int, t: float, state: ControllerState) -> bytes:
    """``/controller/state`` message number ``seq`` at bench time ``t`` (s)."""
    return orjson.dumps(
        {
            "seq": seq,
            "t": t,
            "q_ref": state.q_ref,
            "dq_ref": state.dq_ref,
            "q": state.q,
            "dq": state.dq,
            "e": state.e,
            "s": state.s,
            "tau": state.tau,
            "tau_actual": state.tau_actual,
            "f_hat": state.f_hat,
            "theta": state.theta,
            "period": state.period,
            "latency": state.latency,
            "compute": state.compute,
            "late": state.late,
            "approach": state.approach,
        }
    )


def encode_plant_truth(seq: int, t: float, truth: PlantTruth) -> bytes:
    """``/plant/truth`` message number ``seq`` at bench time ``t`` (s)."""
    return orjson.dumps(
        {
            "seq": seq,
            "t": t,
            "q": truth.q,
            "dq": truth.dq,
            "friction": truth.friction,
            "motor_torque": truth.motor_torque,
        }
    )


def encode_drive_status(seq: int, t: float, status: DriveStatus) -> bytes:
    """``/drives/<node>/status`` message number ``seq`` at bench time ``t`` (s)."""
    emcy = status.emcy
    return orjson.dumps(
        {
            "seq": seq,
            "t": t,
            "node": status.node,
            "state": status.state,
            "statusword": status.statusword,
            "emcy": None
            if emcy is None
            else {"code": emcy.code, "register": emcy.register, "text": emcy.text},
        }
    )


def encode_event(seq: int, t: float, event: Event) -> bytes:
    """``/events`` message number ``seq`` at bench time ``t`` (s), a valid ``foxglove.Log``.

    ``level`` is Foxglove's numeric level; ``timestamp`` is ``t`` split into whole seconds and
    nanoseconds, as ``foxglove.Log`` wants it; ``file`` and ``line`` are empty (not source
    locations: bench events come from the bench, not from a line of code).
    """
    ns = round(t * _NS_PER_S)
    return orjson.dumps(
        {
            "seq": seq,
            "t": t,
            "timestamp": {"sec": ns // _NS_PER_S, "nsec": ns % _NS_PER_S},
            "level": LOG_LEVELS[event.level],
            "name": event.name,
            "message": event.message,
            "file": "",
            "line": 0,
        }
    )


def encode_run_metadata(seq: int, t: float, metadata: Mapping[str, object]) -> bytes:
    """``/run/metadata`` message: ``metadata`` (JSON-serialisable values) under its own key."""
    return orjson.dumps({"seq": seq, "t": t, "metadata": metadata})


def encode_run_end(
    seq: int, t: float, end: tuple[str, Mapping[str, int], Mapping[str, int] | None]
) -> bytes:
    """``/run/end/<role>`` message: the role, per MCAP topic how many messages it sent, and
    (``faults``, when there were any to inject) the faults its bus injected per kind."""
    role, sent, faults = end
    message = {"seq": seq, "t": t, "role": role, "sent": sent}
    if faults is not None:
        message["faults"] = faults
    return orjson.dumps(message)
