"""A scripted stand-in for CiA 402 drives on an in-memory port, for the master's unit tests.

Each `FakeDrive` answers what a drive answers (expedited and segmented SDO, NMT, the CiA 402
power state machine on SYNC, TPDO1 every SYNC, TPDO2 on a statusword change) and lets a test
break it: abort an object, never boot, drop its TPDOs, fault. `FakePort` is the port the master
sees: what it sends is handed to the drives at once, their answers queue for `recv`.
"""

import struct
import threading
import time
from collections import deque

from drivers.cia402 import objects as od
from drivers.cia402.states import STATE_CODES, PowerState
from drivers.codec import sdo
from drivers.codec.emcy import Emcy, encode_emcy
from drivers.codec.frame import Frame
from drivers.codec.nmt import NmtCommand, NmtState, decode_nmt, encode_heartbeat
from drivers.codec.pdo import PdoCodec
from drivers.transport.can_port import BusError

_STORE = {  # (index, sub) -> initial value bytes; PDO parameters start as EPOS4 ships them
    (0x1000, 0): struct.pack("<I", od.DEVICE_TYPE_SERVO),
    (0x1008, 0): b"Fake EPOS4 drive",
    (0x1016, 1): struct.pack("<I", 0),
    (0x1017, 0): struct.pack("<H", 0),
    (0x1018, 1): struct.pack("<I", 0xFB),
    (0x1018, 2): struct.pack("<I", 0x60500000),
    (0x1018, 3): struct.pack("<I", 0x01700000),
    (0x1018, 4): struct.pack("<I", 0x12345678),
    (0x6007, 0): struct.pack("<h", 3),
    (0x6041, 0): struct.pack("<H", 0x0240),
    (0x6060, 0): struct.pack("<b", 0),
    (0x6061, 0): struct.pack("<b", 0),
    (0x6064, 0): struct.pack("<i", 0),
    (0x6072, 0): struct.pack("<H", 1000),
    (0x607C, 0): struct.pack("<i", 0),
}
for _comm, _map in ((0x1400, 0x1600), (0x1800, 0x1A00), (0x1801, 0x1A01)):
    _STORE[(_comm, 1)] = struct.pack("<I", 0x80000000)
    _STORE[(_comm, 2)] = struct.pack("<B", 255)
    _STORE[(_comm, 3)] = struct.pack("<H", 0)
    _STORE[(_comm, 5)] = struct.pack("<H", 0)
    _STORE[(_map, 0)] = struct.pack("<B", 0)
    for _sub in range(1, 9):
        _STORE[(_map, _sub)] = struct.pack("<I", 0)


class FakeDrive:
    """One drive on node `node`; the public attributes are the test's levers."""

    def __init__(self, node: int) -> None:
        self.node = node
        self.store = dict(_STORE)
        self.aborts: dict[tuple[int, int], int] = {}  # object -> abort code it answers
        self.ignore_writes: set[tuple[int, int]] = set()  # acked but not stored
        self.boots = True
        self.silent = False  # sends no TPDO at all
        self.nmt = NmtState.PRE_OPERATIONAL
        self.state = PowerState.SWITCH_ON_DISABLED
        self.controlword = 0
        self.torque = 0
        self.position = 0
        self.applied: list[int] = []  # controlword applied at each SYNC
        self._previous_cw = 0
        self._sent_statusword: int | None = None
        self._segments: deque[bytes] = deque()
        self._toggle = 0
        self._rpdo = PdoCodec(od.RPDO1_MAPPING)
        self._tpdo1 = PdoCodec(od.TPDO1_MAPPING)
        self._tpdo2 = PdoCodec(od.TPDO2_MAPPING)

    @property
    def statusword(self) -> int:
        return STATE_CODES[self.state] | 0x0200  # bit 9 remote

    def handle(self, frame: Frame) -> list[Frame]:
        if frame.can_id == 0x000:
            return self._nmt(frame)
        if frame.can_id == 0x600 + self.node:
            return [self._sdo(sdo.decode_request(frame))]
        if frame.can_id == 0x200 + self.node and self.nmt is NmtState.OPERATIONAL:
            self.controlword, self.torque = self._rpdo.decode(frame)
            return []
        if frame.can_id == 0x080 and not frame.data and self.nmt is NmtState.OPERATIONAL:
            return self._sync()
        return []

    def fault(self, code: int = 0x2310) -> list[Frame]:
        self.state = PowerState.FAULT
        return [encode_emcy(self.node, Emcy(code, 0x01))]

    def _nmt(self, frame: Frame) -> list[Frame]:
        command, node = decode_nmt(frame)
        if node not in (0, self.node):
            return []
        if command is NmtCommand.RESET_COMMUNICATION:
            self.nmt = NmtState.PRE_OPERATIONAL
            return [encode_heartbeat(self.node, NmtState.BOOTUP)] if self.boots else []
        if command is NmtCommand.START:
            self.nmt = NmtState.OPERATIONAL
        elif command is NmtCommand.STOP:
            self.nmt = NmtState.STOPPED
        return []

    def _sdo(self, request: sdo.SdoRequest) -> Frame:
        n = self.node
        if isinstance(request, sdo.SegmentRequest):
            chunk = self._segments.popleft()
            reply = sdo.upload_segment(n, request.toggle, chunk, not self._segments)
            return reply
        key = (request.index, request.subindex)
        if key in self.aborts:
            return sdo.abort(n, *key, self.aborts[key])
        if key not in self.store:
            return sdo.abort(n, *key, 0x06020000)
        if isinstance(request, sdo.InitiateUpload):
            value = self.store[key]
            if key == (od.STATUSWORD, 0):
                value = struct.pack("<H", self.statusword)
            elif key == (od.POSITION_ACTUAL, 0):
                value = struct.pack("<i", self.position)
            if len(value) <= 4:
                return sdo.upload_expedited(n, *key, value)
            self._segments = deque(value[i : i + 7] for i in range(0, len(value), 7))
            return sdo.upload_segmented(n, *key, len(value))
        assert isinstance(request, sdo.InitiateDownload) and request.data is not None
        if len(request.data) != len(self.store[key]):
            return sdo.abort(n, *key, 0x06070010)
        if key not in self.ignore_writes:
            self.store[key] = request.data
            if key == (od.MODES_OF_OPERATION, 0):  # the mode takes at once, as on an EPOS4
                self.store[(od.MODES_OF_OPERATION_DISPLAY, 0)] = request.data
        return sdo.download_ack(n, *key)

    def _sync(self) -> list[Frame]:
        self._apply(self.controlword)
        self.applied.append(self.controlword)
        if self.state is PowerState.OPERATION_ENABLED:
            self.position += self.torque
        if self.silent:
            return []
        out = [self._tpdo1.encode(0x180 + self.node, self.position, self.torque * 2)]
        if self.statusword != self._sent_statusword:
            self._sent_statusword = self.statusword
            out.append(self._tpdo2.encode(0x280 + self.node, self.statusword, self.torque))
        return out

    def _apply(self, cw: int) -> None:
        s, S = self.state, PowerState
        rising_reset = cw & 0x80 and not self._previous_cw & 0x80
        self._previous_cw = cw
        if s is S.FAULT:
            if rising_reset:
                self.state = S.SWITCH_ON_DISABLED
            return
        if cw & 0x02 == 0:  # disable voltage
            self.state = S.SWITCH_ON_DISABLED
        elif cw & 0x06 == 0x02:  # quick stop
            self.state = S.QUICK_STOP_ACTIVE if s is S.OPERATION_ENABLED else S.SWITCH_ON_DISABLED
        elif cw & 0x0F == 0x06:  # shutdown
            if s in (S.SWITCH_ON_DISABLED, S.SWITCHED_ON, S.OPERATION_ENABLED):
                self.state = S.READY_TO_SWITCH_ON
        elif cw & 0x0F == 0x07:  # switch on / disable operation
            if s in (S.READY_TO_SWITCH_ON, S.OPERATION_ENABLED):
                self.state = S.SWITCHED_ON
        elif cw & 0x0F == 0x0F and s in (S.SWITCHED_ON, S.QUICK_STOP_ACTIVE):
            self.state = S.OPERATION_ENABLED


class FakePort:
    """The master's port onto fake drives; `injected` frames or bus errors come first."""

    def __init__(self, drives: list[FakeDrive]) -> None:
        self.drives = drives
        self.sent: list[Frame] = []
        self.queue: deque[Frame | BusError] = deque()
        self.closed = False
        self.send_failures = 0  # CanPort's: this port never refuses
        self._lock = threading.Lock()  # the heartbeat thread sends too

    def send(self, frame: Frame) -> None:
        with self._lock:
            self.sent.append(frame)
            for drive in self.drives:
                self.queue.extend(drive.handle(frame))

    def send_many(self, frames: list[Frame], marker: int = 0) -> None:
        for frame in frames:
            self.send(frame)

    def recv(self, timeout: float | None = 0.0) -> Frame | BusError | None:
        if self.queue:
            return self.queue.popleft()
        if timeout:
            time.sleep(timeout)
        return self.queue.popleft() if self.queue else None

    def recover(self) -> bool:
        return True

    def take_injected(self) -> list:
        return []  # CanPort's: no fault plan here

    def close(self) -> None:
        self.closed = True

    def sent_to(self, can_id: int) -> list[Frame]:
        return [f for f in self.sent if f.can_id == can_id]
