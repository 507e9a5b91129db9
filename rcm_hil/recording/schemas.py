"""JSON Schemas of the recorded channels, so that Foxglove can plot and list every field.

MCAP channels use message encoding ``json`` and schema encoding ``jsonschema``. ``/events``
uses Foxglove's own ``foxglove.Log`` schema (plus ``seq`` and ``t``) so Foxglove's Log panel
shows it. Field names follow :mod:`rcm_hil.telemetry.encoding`; vectors are arrays of 3 in joint
order 5, 6, 7, SI units.
"""

from types import MappingProxyType

import orjson

from rcm_hil.telemetry import keys

SCHEMA_ENCODING = "jsonschema"
MESSAGE_ENCODING = "json"

_SEQ = {"type": "integer", "minimum": 0, "description": "per-topic sequence number, from 0"}
_T = {"type": "number", "description": "bench time, s"}


def _vec3(description: str) -> dict:
    return {
        "type": "array",
        "items": {"type": "number"},
        "minItems": 3,
        "maxItems": 3,
        "description": f"{description}, joints 5, 6, 7",
    }


def _nullable(schema: dict) -> dict:
    return {**schema, "type": [schema["type"], "null"]}


def _object(title: str | None, description: str, properties: dict) -> dict:
    """The schema named ``title`` (a topic's, :mod:`rcm_hil.telemetry.keys`) of a message."""
    return {
        "title": title,
        "description": description,
        "type": "object",
        "properties": {"seq": _SEQ, "t": _T, **properties},
        "required": ["seq", "t", *properties],
    }


CONTROLLER_STATE = _object(
    keys.CONTROLLER_STATE.schema,
    "one control cycle",
    {
        "q_ref": _vec3("reference position, rad, rad, m"),
        "dq_ref": _vec3("reference velocity, rad/s, rad/s, m/s"),
        "q": _vec3("measured position, rad, rad, m"),
        "dq": _vec3("measured velocity, rad/s, rad/s, m/s"),
        "e": _vec3("tracking error q - q_ref, rad, rad, m"),
        "s": _vec3("sliding variable"),
        "tau": _vec3("commanded torque/force, N·m, N·m, N"),
        "tau_actual": _vec3(
            "torque/force the drives report (0x6077 torque actual at this SYNC), N·m, N·m, N"
        ),
        "f_hat": _nullable(_vec3("friction estimate (FSMCC), N·m, N·m, N")),
        "theta": {
            "type": ["array", "null"],
            "items": {"type": "array", "items": {"type": "number"}},
            "description": "adaptive fuzzy consequents per compensated joint (FSMCC)",
        },
        "period": {"type": "number", "description": "time since the previous cycle, s"},
        "latency": {
            "type": ["number", "null"],
            "description": "SYNC to last TPDO1, s; null when one was missing at the deadline",
        },
        "compute": {"type": "number", "description": "control law computation time, s"},
        "late": {"type": "boolean", "description": "the cycle missed its deadline"},
        "approach": {
            "type": "boolean",
            "description": "a cycle of the approach move before "
            "tracking: its reference is the approach's path, not the trajectory",
        },
    },
)

PLANT_TRUTH = _object(
    keys.PLANT_TRUTH.schema,
    "the emulator's true joint state",
    {
        "q": _vec3("position, rad, rad, m"),
        "dq": _vec3("velocity, rad/s, rad/s, m/s"),
        "friction": _vec3("friction at the joint, N·m, N·m, N"),
        "motor_torque": _vec3("motor torque at the joint, N·m, N·m, N"),
    },
)

DRIVE_STATUS = _object(
    keys.DRIVE_STATUS.schema,
    "one CiA 402 drive's state",
    {
        "node": {"type": "integer", "minimum": 1, "maximum": 127, "description": "node id"},
        "state": {"type": "string", "description": "CiA 402 power state"},
        "statusword": {
            "type": "integer",
            "minimum": 0,
            "maximum": 0xFFFF,
            "description": "0x6041 statusword",
        },
        "emcy": {
            "type": ["object", "null"],
            "description": "last emergency, if any",
            "properties": {
                "code": {"type": "integer", "description": "EMCY error code (u16)"},
                "register": {"type": "integer", "description": "error register 0x1001"},
                "text": {"type": "string", "description": "meaning of the code"},
            },
        },
    },
)

# foxglove.Log as published by foxglove/schemas, with the bench's seq and t added.
LOG = _object(
    keys.EVENTS.schema,
    "A log message",
    {
        "timestamp": {
            "type": "object",
            "title": "time",
            "description": "Timestamp of log message",
            "properties": {
                "sec": {"type": "integer", "minimum": 0},
                "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999},
            },
        },
        "level": {
            "title": "foxglove.LogLevel",
            "description": "Log level",
            "oneOf": [
                {"title": name, "const": value}
                for value, name in enumerate(
                    ("UNKNOWN", "DEBUG", "INFO", "WARNING", "ERROR", "FATAL")
                )
            ],
        },
        "message": {"type": "string", "description": "Log message"},
        "name": {"type": "string", "description": "Process or node name"},
        "file": {"type": "string", "description": "Filename"},
        "line": {"type": "integer", "minimum": 0, "description": "Line number in the file"},
    },
)

CAN_FRAME = _object(
    keys.CAN.schema,
    "one classical CAN frame as its sender sent it",
    {
        "channel": {"type": "string", "description": "CAN channel name"},
        "sender": {"type": "integer", "minimum": 0, "description": "sending bus instance id"},
        "id": {
            "type": "integer",
            "minimum": 0,
            "description": "arbitration id (error class for error frames)",
        },
        "extended": {"type": "boolean", "description": "29-bit identifier"},
        "remote": {"type": "boolean", "description": "remote (RTR) frame"},
        "error": {"type": "boolean", "description": "error frame"},
        "dlc": {"type": "integer", "minimum": 0, "maximum": 8, "description": "data length code"},
        "data": {
            "type": "string",
            "pattern": "^([0-9a-f]{2})*$",
            "description": "data bytes, lowercase hex",
        },
    },
)
CAN_FRAME["properties"]["seq"] = {**_SEQ, "description": "per-sender frame sequence number"}
CAN_FRAME["properties"]["t"] = {
    "type": "number",
    "description": "bench time of the frame's cycle, s",
}

#: Schema name → schema, for every channel the recorder writes with a schema.
SCHEMAS: MappingProxyType[str, dict] = MappingProxyType(
    {
        schema["title"]: schema
        for schema in (CONTROLLER_STATE, PLANT_TRUTH, DRIVE_STATUS, LOG, CAN_FRAME)
    }
)


def schema_bytes(name: str) -> bytes:
    """The schema ``name`` as the bytes of an MCAP schema record."""
    return orjson.dumps(SCHEMAS[name])
