"""The in-process runs' telemetry: the bench's publisher writing straight into a recorder gives
each topic's bytes, sequence numbers and end-of-run counts as over Zenoh."""

from rcm_hil.recording.direct_telemetry import direct_telemetry
from rcm_hil.recording.reader import read_run
from rcm_hil.recording.recorder import Recorder
from rcm_hil.telemetry.messages import ControllerState, DriveStatus, Event

V = (0.1, 0.2, 0.3)
STATE = ControllerState(V, V, V, V, V, V, V, V, None, None, 0.001, 0.0002, 0.00005, False)


def test_every_sample_is_recorded_at_once_on_its_channel_and_counted(run_dir):
    path = run_dir / "direct.mcap"
    recorder = Recorder(None, "r1", path)
    telemetry = direct_telemetry(recorder, "r1", nodes=(5,))
    telemetry.publish_run_metadata(0.0, {"run_id": "r1"})
    seqs = [telemetry.publish_controller_state(k * 0.001, STATE) for k in range(3)]
    telemetry.publish_drive_status(0.0, DriveStatus(5, "operation enabled", 0x27, None))
    telemetry.publish_event(0.002, Event("info", "test", "hello"))
    telemetry.publish_run_end(0.003, "controller")
    stats = recorder.close()

    assert seqs == [0, 1, 2]
    log = read_run(path)
    assert log.complete and stats.lost == 0
    assert [m["seq"] for m in log.channels["/controller/state"]] == [0, 1, 2]
    assert [m["state"] for m in log.channels["/drives/5/status"]] == ["operation enabled"]
    assert [m["message"] for m in log.channels["/events"]] == ["hello"]
    assert log.metadata["run"] == {"run_id": "r1"}
    assert log.metadata["run.end.controller"] == {
        "/controller/state": "3",
        "/events": "1",
        "/drives/5/status": "1",
    }
