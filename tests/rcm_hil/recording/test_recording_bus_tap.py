"""A real bus (here python-can's in-process `virtual` interface stands in for SocketCAN) is
recorded on /can/frames like the virtual bus: every frame, numbered, on its channel."""

import threading

import can

from rcm_hil.recording.reader import read_run
from rcm_hil.recording.recorder import run_recorder
from rcm_hil.telemetry.liveliness import wait_alive


def test_run_recorder_taps_a_python_can_bus(router, endpoint, run_dir):
    path = run_dir / "tap.mcap"
    stop = threading.Event()
    recorder = threading.Thread(
        target=run_recorder,
        args=(endpoint, "tap-run", path, stop),
        kwargs={"can_bus": ("virtual", "can0-tap")},
    )
    recorder.start()
    sender = can.Bus(interface="virtual", channel="can0-tap")
    try:
        # the recorder declares its token once its tap has opened the bus
        wait_alive(router, "tap-run", ["recorder"], timeout=10)
        for n in range(5):
            sender.send(
                can.Message(
                    arbitration_id=0x185, is_extended_id=False, data=n.to_bytes(8, "little")
                )
            )
        # No wait: a tap hands on at its close what its bus received before, and python-can's
        # virtual bus has delivered a frame when send() returns.
    finally:
        stop.set()
        recorder.join(10)
        sender.shutdown()
    log = read_run(path)
    assert log.complete
    frames = log.channels["/can/frames"]
    assert [f["seq"] for f in frames] == [0, 1, 2, 3, 4]
    assert {f["channel"] for f in frames} == {"can0-tap"}
    assert [f["data"] for f in frames] == [n.to_bytes(8, "little").hex() for n in range(5)]
    assert all(f["id"] == 0x185 and f["dlc"] == 8 for f in frames)
