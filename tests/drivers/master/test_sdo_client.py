"""The SDO client against byte-literal frames of CiA 301 §7.2.4.3 (frames written candump-style).

Expedited upload of 0x1000 (device type 0x00020192 of a CiA 402 servo), expedited download of
0x1017 = 100 ms, a segmented upload of 0x1008 and a segmented download, toggle and abort cases.
"""

import pytest

from drivers.codec import sdo
from drivers.codec.frame import Frame
from drivers.master.errors import SdoError
from drivers.master.sdo_client import DownloadTransfer, SdoClient, UploadTransfer


def frame(text: str) -> Frame:
    can_id, data = text.split("#")
    return Frame(int(can_id, 16), bytes.fromhex(data))


def response(text: str) -> sdo.SdoResponse:
    return sdo.decode_response(frame(text))


def test_expedited_upload_of_device_type():
    t = UploadTransfer(5, 0x1000, 0)
    assert t.start() == frame("605#4000100000000000")
    # scs 2, n = 0, e = 1, s = 1: 0x43, four data bytes 92 01 02 00.
    assert t.on_response(response("585#4300100092010200")) is None
    assert t.done and t.error is None
    assert t.data == bytes.fromhex("92010200")


def test_segmented_upload_alternates_the_toggle():
    t = UploadTransfer(5, 0x1008, 0)
    assert t.start() == frame("605#4008100000000000")
    # 0x41: segmented, size indicated (11 bytes).
    assert t.on_response(response("585#410810000B000000")) == frame("605#6000000000000000")
    # segment toggle 0, 7 bytes, not last: 0x00
    assert t.on_response(response("585#0045504F53342044")) == frame("605#7000000000000000")
    # toggle 1, 4 bytes (n = 3), last: 0x10 | 3 << 1 | 1 = 0x17
    assert t.on_response(response("585#1772697665000000")) is None
    assert t.done
    assert t.data == b"EPOS4 Drive"


def test_segment_with_the_wrong_toggle_is_aborted_by_the_client():
    t = UploadTransfer(5, 0x1008, 0)
    t.start()
    t.on_response(response("585#410810000B000000"))
    t.on_response(response("585#0045504F53342044"))
    # The server repeats toggle 0: the client aborts with 0x05030000 (toggle bit not alternated).
    assert t.on_response(response("585#0745504F53342044")) == frame("605#8008100000000305")
    assert t.error is not None and t.error.abort_code == 0x05030000
    assert "0x1008:00" in str(t.error) and "toggle" in str(t.error)


def test_expedited_download_of_producer_heartbeat():
    t = DownloadTransfer(5, 0x1017, 0, (100).to_bytes(2, "little"))
    # 0x2B: expedited, size indicated, 2 bytes.
    assert t.start() == frame("605#2B17100064000000")
    assert t.on_response(response("585#6017100000000000")) is None
    assert t.done and t.error is None


def test_segmented_download_of_ten_bytes():
    data = bytes(range(1, 11))
    t = DownloadTransfer(5, 0x2000, 1, data)
    assert t.start() == frame("605#210020010A000000")
    assert t.on_response(response("585#6000200100000000")) == frame("605#0001020304050607")
    # toggle 1, 3 bytes (n = 4), last: 0x10 | 4 << 1 | 1 = 0x19
    assert t.on_response(response("585#2000000000000000")) == frame("605#1908090A00000000")
    assert t.on_response(response("585#3000000000000000")) is None
    assert t.done


def test_download_ack_with_wrong_toggle_fails():
    t = DownloadTransfer(5, 0x2000, 1, bytes(10))
    t.start()
    t.on_response(response("585#6000200100000000"))
    assert t.on_response(response("585#3000000000000000")) == frame("605#8000200100000305")
    assert t.error is not None


def test_server_abort_names_node_object_and_meaning():
    t = UploadTransfer(5, 0x1000, 0)
    t.start()
    assert t.on_response(response("585#8000100000000206")) is None
    assert t.error is not None
    message = str(t.error)
    assert "node 5" in message
    assert "0x1000:00" in message
    assert "0x06020000" in message and "object does not exist" in message


def test_answer_for_another_object_is_aborted():
    t = UploadTransfer(5, 0x1000, 0)
    t.start()
    assert t.on_response(response("585#4318100001000000")) == frame("605#8000100001000405")
    assert t.error is not None and t.error.abort_code == 0x05040001


class ScriptedPort:
    """Answers each request with the next scripted frames (None: silence)."""

    def __init__(self, script: list[list[Frame]]) -> None:
        self.script = script
        self.sent: list[Frame] = []
        self.pending: list[Frame] = []

    def send(self, f: Frame) -> None:
        self.sent.append(f)
        if self.script:
            self.pending.extend(self.script.pop(0))

    def recv(self, timeout: float | None = 0.0) -> Frame | None:
        return self.pending.pop(0) if self.pending else None


def test_client_hands_foreign_frames_to_the_dispatcher_in_order():
    tpdo = frame("185#0100000002000000")
    heartbeat = frame("706#05")
    port = ScriptedPort([[tpdo, heartbeat, frame("585#4300100092010200")]])
    seen: list[Frame] = []
    client = SdoClient(port, 5, seen.append, timeout=0.05)
    assert client.read_u32(0x1000, 0) == 0x00020192
    assert seen == [tpdo, heartbeat]


def test_client_typed_write_sends_the_standard_frame():
    port = ScriptedPort([[frame("585#6060600000000000")]])
    SdoClient(port, 5, lambda item: None).write_i8(0x6060, 0, 10)
    assert port.sent == [frame("605#2F6060000A000000")]


def test_client_timeout_aborts_and_names_the_object():
    port = ScriptedPort([[]])
    client = SdoClient(port, 7, lambda item: None, timeout=0.02)
    with pytest.raises(SdoError, match=r"node 7: SDO 0x1018:02: timeout") as caught:
        client.read_u32(0x1018, 2)
    # The client tells the server too: abort 0x05040000 (SDO protocol timed out).
    assert port.sent[-1] == frame("607#8018100200000405")
    assert caught.value.abort_code == 0x05040000


def test_client_rejects_a_value_of_the_wrong_length():
    port = ScriptedPort([[frame("585#4B00100092010000")]])
    with pytest.raises(SdoError, match="expected 4 bytes, got 2"):
        SdoClient(port, 5, lambda item: None).read_u32(0x1000, 0)


def test_client_segmented_upload_round_trip():
    port = ScriptedPort(
        [
            [frame("585#410810000B000000")],
            [frame("585#0045504F53342044")],
            [frame("585#1772697665000000")],
        ]
    )
    assert SdoClient(port, 5, lambda item: None).upload(0x1008, 0) == b"EPOS4 Drive"
