"""SDO client (CiA 301 §7.2.4.3): sans-IO transfer machines and a blocking client over a port.

A transfer machine turns server responses into the next request and ends `done` with its data or
with an `SdoError` in `error`; when the client itself aborts (toggle error, unexpected answer) it
hands back the abort frame the server is owed. `SdoClient` drives one transfer at a time over a
port and is meant for boot-time configuration, not for the 1 kHz cycle: every frame that is not
its response goes to a dispatcher, so PDOs, heartbeats and EMCYs arriving meanwhile are not lost.
"""

import struct
import time
from collections.abc import Callable

from drivers.codec import sdo, sdo_abort
from drivers.codec.frame import Frame, FrameError
from drivers.master.errors import SdoError
from drivers.transport.can_port import BusError, CanPort

Dispatcher = Callable[[Frame | BusError], None]


class _Transfer:
    """State shared by upload and download: the object, the toggle, the outcome."""

    def __init__(self, node: int, index: int, subindex: int) -> None:
        self.node = node
        self.index = index
        self.subindex = subindex
        self.toggle = 0
        self.done = False
        self.error: SdoError | None = None

    def _fail(self, reason: str, abort_code: int | None) -> None:
        self.error = SdoError(self.node, self.index, self.subindex, reason, abort_code)

    def client_abort(self, code: int, reason: str) -> Frame:
        """Fail with `reason` and return the abort frame (`code`) the client sends so that the
        server drops the transfer too."""
        self._fail(f"{reason}; client aborted with 0x{code:08X} ({sdo_abort.describe(code)})", code)
        return sdo.abort(self.node, self.index, self.subindex, code, from_server=False)

    def timed_out(self, timeout: float) -> Frame:
        """Fail on a missing response (after `timeout` s) and return the client's abort frame."""
        return self.client_abort(sdo_abort.TIMED_OUT, f"timeout: no response within {timeout:g} s")

    def _server_abort(self, response: sdo.Abort) -> None:
        self._fail(response.describe(), response.code)

    def _addressed(self, index: int, subindex: int) -> bool:
        return (index, subindex) == (self.index, self.subindex)

    def _next_segment_toggle(self, toggle: int) -> bool:
        """Whether a segment's toggle is the one expected; advances it when so."""
        if toggle != self.toggle:
            return False
        self.toggle ^= 1
        return True


class UploadTransfer(_Transfer):
    """Reads index:subindex, expedited or segmented; `data` holds the value once `done`."""

    def __init__(self, node: int, index: int, subindex: int) -> None:
        super().__init__(node, index, subindex)
        self.data = b""
        self._size: int | None = None
        self._segmented = False

    def start(self) -> Frame:
        """The initiate-upload request."""
        return sdo.upload_request(self.node, self.index, self.subindex)

    def on_response(self, response: sdo.SdoResponse) -> Frame | None:
        """The next request (or the client's abort) for a server response; None when none."""
        if isinstance(response, sdo.Abort):
            self._server_abort(response)
            return None
        if not self._segmented:
            return self._on_initiate(response)
        if not isinstance(response, sdo.Segment):
            return self.client_abort(
                sdo_abort.UNKNOWN_COMMAND, f"expected an upload segment, got {response}"
            )
        if not self._next_segment_toggle(response.toggle):
            return self.client_abort(
                sdo_abort.TOGGLE_NOT_ALTERNATED, "upload segment toggle bit not alternated"
            )
        self.data += response.data
        if not response.last:
            return sdo.segment_request(self.node, self.toggle)
        if self._size is not None and len(self.data) != self._size:
            return self.client_abort(
                sdo_abort.LENGTH_MISMATCH,
                f"server announced {self._size} bytes, sent {len(self.data)}",
            )
        self.done = True
        return None

    def _on_initiate(self, response: sdo.SdoResponse) -> Frame | None:
        if isinstance(response, sdo.UploadExpedited) and self._addressed(
            response.index, response.subindex
        ):
            self.data = response.data
            self.done = True
            return None
        if isinstance(response, sdo.UploadSegmented) and self._addressed(
            response.index, response.subindex
        ):
            self._segmented = True
            self._size = response.size
            return sdo.segment_request(self.node, self.toggle)
        return self.client_abort(
            sdo_abort.UNKNOWN_COMMAND, f"unexpected answer to an upload: {response}"
        )


class DownloadTransfer(_Transfer):
    """Writes `data` to index:subindex, expedited for ≤ 4 bytes, else segmented."""

    def __init__(self, node: int, index: int, subindex: int, data: bytes) -> None:
        super().__init__(node, index, subindex)
        if not data:
            raise ValueError("an SDO download carries at least one byte")
        self._data = data
        self._sent = 0  # bytes handed to segments so far
        self._initiated = False

    def start(self) -> Frame:
        """The initiate-download request (expedited data inline, or the segmented size)."""
        return sdo.download_request(self.node, self.index, self.subindex, self._data)

    def on_response(self, response: sdo.SdoResponse) -> Frame | None:
        """The next request (or the client's abort) for a server response; None when none."""
        if isinstance(response, sdo.Abort):
            self._server_abort(response)
            return None
        if not self._initiated:
            if not (
                isinstance(response, sdo.DownloadAck)
                and self._addressed(response.index, response.subindex)
            ):
                return self.client_abort(
                    sdo_abort.UNKNOWN_COMMAND, f"unexpected answer to a download: {response}"
                )
            self._initiated = True
            if len(self._data) <= sdo.EXPEDITED_MAX:
                self.done = True
                return None
            return self._next_segment()
        if not isinstance(response, sdo.SegmentAck):
            return self.client_abort(
                sdo_abort.UNKNOWN_COMMAND, f"expected a segment ack, got {response}"
            )
        if not self._next_segment_toggle(response.toggle):
            return self.client_abort(
                sdo_abort.TOGGLE_NOT_ALTERNATED, "download ack toggle bit not alternated"
            )
        if self._sent == len(self._data):
            self.done = True
            return None
        return self._next_segment()

    def _next_segment(self) -> Frame:
        chunk = self._data[self._sent : self._sent + sdo.SEGMENT_MAX]
        self._sent += len(chunk)
        return sdo.download_segment(self.node, self.toggle, chunk, self._sent == len(self._data))


_U8, _I8 = struct.Struct("<B"), struct.Struct("<b")
_U16, _I16 = struct.Struct("<H"), struct.Struct("<h")
_U32, _I32 = struct.Struct("<I"), struct.Struct("<i")


class SdoClient:
    """Blocking SDO client of one node on a port (boot-time configuration).

    `timeout` (s) bounds the wait for each server response; `dispatch` receives every frame or
    bus error that arrives meanwhile and is not this client's response.
    """

    def __init__(
        self,
        port: CanPort,
        node: int,
        dispatch: Dispatcher,
        timeout: float = 0.5,
    ) -> None:
        self.port = port
        self.node = node
        self.timeout = timeout
        self._dispatch = dispatch
        self._response_id = sdo.SDO_RESPONSE_BASE + node

    def upload(self, index: int, subindex: int) -> bytes:
        """The value of index:subindex as the server sends it (raises SdoError)."""
        transfer = UploadTransfer(self.node, index, subindex)
        self._run(transfer, transfer.start())
        return transfer.data

    def download(self, index: int, subindex: int, data: bytes) -> None:
        """Write `data` to index:subindex (raises SdoError)."""
        transfer = DownloadTransfer(self.node, index, subindex, data)
        self._run(transfer, transfer.start())

    def _run(self, transfer: UploadTransfer | DownloadTransfer, request: Frame) -> None:
        self.port.send(request)
        while not transfer.done:
            try:
                response = sdo.decode_response(self._await_response())
            except FrameError as bad:
                reply = transfer.client_abort(
                    sdo_abort.UNKNOWN_COMMAND, f"malformed response: {bad}"
                )
            except TimeoutError:
                reply = transfer.timed_out(self.timeout)
            else:
                reply = transfer.on_response(response)
            if reply is not None:
                self.port.send(reply)
            if transfer.error is not None:
                raise transfer.error

    def _await_response(self) -> Frame:
        deadline = time.monotonic() + self.timeout
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise TimeoutError
            item = self.port.recv(remaining)
            if item is None:
                raise TimeoutError
            if isinstance(item, Frame) and item.can_id == self._response_id:
                return item
            self._dispatch(item)

    def _read(self, index: int, subindex: int, fmt: struct.Struct) -> int:
        data = self.upload(index, subindex)
        if len(data) != fmt.size:
            raise SdoError(
                self.node, index, subindex, f"expected {fmt.size} bytes, got {len(data)}"
            )
        return fmt.unpack(data)[0]

    def _write(self, index: int, subindex: int, fmt: struct.Struct, value: int) -> None:
        try:
            data = fmt.pack(value)
        except struct.error:
            raise ValueError(f"{value} does not fit {fmt.size} bytes ({fmt.format})") from None
        self.download(index, subindex, data)

    def read_u8(self, index: int, subindex: int) -> int:
        return self._read(index, subindex, _U8)

    def read_i8(self, index: int, subindex: int) -> int:
        return self._read(index, subindex, _I8)

    def read_u16(self, index: int, subindex: int) -> int:
        return self._read(index, subindex, _U16)

    def read_u32(self, index: int, subindex: int) -> int:
        return self._read(index, subindex, _U32)

    def read_i32(self, index: int, subindex: int) -> int:
        return self._read(index, subindex, _I32)

    def write_u8(self, index: int, subindex: int, value: int) -> None:
        self._write(index, subindex, _U8, value)

    def write_i8(self, index: int, subindex: int, value: int) -> None:
        self._write(index, subindex, _I8, value)

    def write_u16(self, index: int, subindex: int, value: int) -> None:
        self._write(index, subindex, _U16, value)

    def write_i16(self, index: int, subindex: int, value: int) -> None:
        self._write(index, subindex, _I16, value)

    def write_u32(self, index: int, subindex: int, value: int) -> None:
        self._write(index, subindex, _U32, value)

    def write_i32(self, index: int, subindex: int, value: int) -> None:
        self._write(index, subindex, _I32, value)
