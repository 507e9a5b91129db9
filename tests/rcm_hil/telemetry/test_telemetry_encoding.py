"""The JSON wire format, byte for byte, and its agreement with the recorder's JSON Schemas."""

from dataclasses import replace

import orjson
import pytest

from rcm_hil.recording import schemas
from rcm_hil.telemetry.encoding import (
    encode_controller_state,
    encode_drive_status,
    encode_event,
    encode_plant_truth,
    encode_run_metadata,
)
from rcm_hil.telemetry.messages import (
    ControllerState,
    DriveStatus,
    Emcy,
    Event,
    PlantTruth,
)

STATE = ControllerState(
    q_ref=(0.5, -0.25, 0.125),
    dq_ref=(1.0, 0.0, -1.0),
    q=(0.5, -0.25, 0.1),
    dq=(1.0, 0.0, -1.5),
    e=(0.0, 0.0, -0.025),
    s=(0.0, 0.0, -0.75),
    tau=(1.5, -2.0, 3.0),
    tau_actual=(1.25, -2.0, 2.5),
    f_hat=None,
    theta=None,
    period=0.001,
    latency=0.0002,
    compute=5e-05,
    late=False,
)


def test_controller_state_bytes():
    assert encode_controller_state(7, 0.007, STATE) == (
        b'{"seq":7,"t":0.007,"q_ref":[0.5,-0.25,0.125],"dq_ref":[1.0,0.0,-1.0],'
        b'"q":[0.5,-0.25,0.1],"dq":[1.0,0.0,-1.5],"e":[0.0,0.0,-0.025],"s":[0.0,0.0,-0.75],'
        b'"tau":[1.5,-2.0,3.0],"tau_actual":[1.25,-2.0,2.5],"f_hat":null,"theta":null,'
        b'"period":0.001,"latency":0.0002,"compute":0.00005,"late":false,"approach":false}'
    )


def test_drive_status_bytes_with_an_emcy():
    status = DriveStatus(5, "fault", 0x0218, Emcy(0x2310, 0x03, "over-current"))
    assert encode_drive_status(0, 1.25, status) == (
        b'{"seq":0,"t":1.25,"node":5,"state":"fault","statusword":536,'
        b'"emcy":{"code":8976,"register":3,"text":"over-current"}}'
    )


def test_event_bytes_are_a_foxglove_log():
    event = Event("error", "controller", "following error on joint 6")
    assert encode_event(2, 12.5, event) == (
        b'{"seq":2,"t":12.5,"timestamp":{"sec":12,"nsec":500000000},"level":4,'
        b'"name":"controller","message":"following error on joint 6","file":"","line":0}'
    )


def test_unknown_event_level_is_refused():
    with pytest.raises(ValueError, match="level"):
        Event("loud", "x", "y")  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("payload", "schema"),
    [
        (encode_controller_state(0, 0.0, STATE), schemas.CONTROLLER_STATE),
        (
            encode_controller_state(
                0,
                0.0,
                replace(
                    STATE,
                    f_hat=(0.1, 0.2, 0.3),
                    theta=((1.0, 2.0), (3.0, 4.0)),
                    late=True,
                    approach=True,
                ),
            ),
            schemas.CONTROLLER_STATE,
        ),
        (
            encode_plant_truth(0, 0.0, PlantTruth((0.0,) * 3, (0.0,) * 3, (0.1,) * 3, (1.0,) * 3)),
            schemas.PLANT_TRUTH,
        ),
        (
            encode_drive_status(0, 0.0, DriveStatus(6, "operation enabled", 0x0237, None)),
            schemas.DRIVE_STATUS,
        ),
        (encode_event(0, 0.0, Event("info", "supervisor", "start")), schemas.LOG),
    ],
)
def test_every_message_has_exactly_the_fields_its_schema_requires(payload, schema):
    message = orjson.loads(payload)
    assert set(message) == set(schema["required"]) == set(schema["properties"])


def test_run_metadata_keeps_its_content_under_one_key():
    payload = encode_run_metadata(0, 0.0, {"run_id": "r1", "config": {"period": 0.001}})
    assert payload == b'{"seq":0,"t":0.0,"metadata":{"run_id":"r1","config":{"period":0.001}}}'
