"""The master's bursts from a recording, and the lockstep handshake (a stand-in port)."""

import orjson
import pytest

from drivers.codec.frame import Frame
from drivers.transport.can_port import CycleMarker
from rcm_hil.replay.bus_player import BusPlayer, master_frames
from rcm_hil.replay.errors import ReplayError
from rcm_hil.replay.pacing import Pacer
from rcm_hil.replay.source import Recorded

MASTER, DRIVE = 7, 9


def frame(seq: int, t: float, sender: int, can_id: int, data: str, sent: int) -> Recorded:
    message = {
        "seq": seq,
        "t": t,
        "channel": "c",
        "sender": sender,
        "id": can_id,
        "extended": False,
        "remote": False,
        "error": False,
        "dlc": len(data) // 2,
        "data": data,
    }
    return Recorded("/can/frames", round(t * 1e9), sent, orjson.dumps(message))


# boot: NMT reset of node 5, its boot-up, an SDO request and answer; cycle 1 (RPDO1 + SYNC) at
# t = 0 and cycle 2 at t = 1 ms, each answered by the drive's TPDO1
RECORDED = [
    frame(0, 0.0, MASTER, 0x000, "8205", sent=100),
    frame(0, 0.0, DRIVE, 0x705, "00", sent=150),
    frame(1, 0.0, MASTER, 0x605, "4000100000000000", sent=200),
    frame(1, 0.0, DRIVE, 0x585, "4300100092010200", sent=250),
    frame(2, 0.0, MASTER, 0x205, "06000000", sent=300),
    frame(3, 0.0, MASTER, 0x080, "", sent=300),
    frame(2, 0.0, DRIVE, 0x185, "0000000000000000", sent=350),
    frame(4, 0.001, MASTER, 0x205, "07000000", sent=400),
    frame(5, 0.001, MASTER, 0x080, "", sent=400),
]


def test_the_masters_frames_go_in_its_own_bursts_in_its_send_order():
    bursts = master_frames(reversed(RECORDED)).bursts
    assert [(b.due, b.cycle, b.frames) for b in bursts] == [
        (0, False, (Frame(0x000, b"\x82\x05"),)),
        (100, False, (Frame(0x605, bytes.fromhex("4000100000000000")),)),
        (200, True, (Frame(0x205, bytes.fromhex("06000000")), Frame(0x080, b""))),
        (300, True, (Frame(0x205, bytes.fromhex("07000000")), Frame(0x080, b""))),
    ]


def test_on_a_real_bus_whose_tap_gives_every_frame_one_sender_the_cob_ids_tell_them():
    tapped = [
        frame(n, 0.0, 0, orjson.loads(r.data)["id"], orjson.loads(r.data)["data"], sent=n)
        for n, r in enumerate(RECORDED)
    ]
    # a drive's TPDO2 (0x285) lies between the master's RPDO1 and RPDO2 ids: not the master's
    tapped.append(frame(len(tapped), 0.001, 0, 0x285, "37020000", sent=len(tapped)))
    sent = [f for b in master_frames(tapped).bursts for f in b.frames]
    assert [f.can_id for f in sent] == [0x000, 0x605, 0x205, 0x080, 0x205, 0x080]


def test_a_recording_without_a_master_is_refused():
    with pytest.raises(ValueError, match="no master"):
        master_frames([r for r in RECORDED if orjson.loads(r.data)["sender"] == DRIVE])


class Port:
    """Records what is sent; answers each marked burst with the emulator's next marker."""

    def __init__(self, answer: bool = True) -> None:
        self.sent: list[tuple[tuple[Frame, ...], int]] = []
        self.answer = answer
        self.inbox: list[object] = []
        self.syncs = 0

    def send_many(self, frames, marker: int = 0) -> None:
        self.sent.append((tuple(frames), marker))
        if marker and self.answer:
            self.syncs += 1
            self.inbox += [Frame(0x185, bytes(8)), CycleMarker(self.syncs)]

    def recv(self, timeout=0.0):
        return self.inbox.pop(0) if self.inbox else None


def test_lockstep_sends_each_cycle_with_its_marker_after_the_previous_ones_answer():
    port = Port()
    report = BusPlayer(port, lockstep=True).play(
        master_frames(RECORDED).bursts, Pacer(0, 0.0), lambda: False
    )
    assert [marker for _, marker in port.sent] == [0, 0, 1, 2]
    assert (report.frames, report.bursts, report.cycles, report.clamped) == (6, 4, 2, 0)


def test_lockstep_without_an_emulators_answer_fails_at_the_hang_check():
    player = BusPlayer(Port(answer=False), lockstep=True, marker_timeout=0.05)
    with pytest.raises(ReplayError, match="cycle 1"):
        player.play(master_frames(RECORDED).bursts, Pacer(0, 0.0), lambda: False)


def test_a_torque_limit_holds_rpdo1_and_counts_the_frames_it_changed():
    recorded = [
        frame(0, 0.0, MASTER, 0x080, "", sent=1),
        frame(1, 0.0, MASTER, 0x205, "0f00e803", sent=2),
        frame(2, 0.0, MASTER, 0x206, "0f000a00", sent=2),
    ]
    port = Port()
    report = BusPlayer(port, lockstep=False, torque_limit=100).play(
        master_frames(recorded).bursts, Pacer(0, 0.0), lambda: False
    )
    assert port.sent[1] == (
        (Frame(0x205, bytes.fromhex("0f006400")), Frame(0x206, bytes.fromhex("0f000a00"))),
        0,
    )
    assert report.clamped == 1
