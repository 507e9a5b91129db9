"""The bus across processes: a subprocess on can.Bus(interface="rcm_virtual") echoes frames."""

import subprocess
import sys
from pathlib import Path

import can

PEER = Path(__file__).with_name("echo_peer.py")


def test_a_separate_process_echoes_frames_in_order(make_bus, carrier_kwargs: dict) -> None:
    bus = make_bus()
    assert bus.mode in ("router", "local")
    arguments = [f"{key}={value}" for key, value in carrier_kwargs.items()]
    peer = subprocess.Popen(
        [sys.executable, str(PEER), *arguments], stdout=subprocess.PIPE, text=True
    )
    try:
        assert peer.stdout.readline().split() == [
            "ready",
            "client" if bus.mode == "router" else "local",
        ]
        assert bus.wait_for_receivers(5.0)
        sent = [
            can.Message(
                arbitration_id=0x100 + i, is_extended_id=False, data=i.to_bytes(2, "little")
            )
            for i in range(20)
        ]
        sent.append(can.Message(arbitration_id=0x1234, is_extended_id=True, data=b"\x2a"))
        bus.send_burst(sent)
        echoed = [bus.recv(5.0) for _ in sent]
        assert [(m.arbitration_id, m.is_extended_id, bytes(m.data)) for m in echoed] == [
            (m.arbitration_id + 1, m.is_extended_id, bytes(m.data)) for m in sent
        ]
        assert all(m.sender != bus.sender_id for m in echoed)
        bus.send(can.Message(arbitration_id=0x7FF, is_extended_id=False))
        assert peer.wait(5.0) == 0
    finally:
        if peer.poll() is None:
            peer.kill()
            peer.wait()
