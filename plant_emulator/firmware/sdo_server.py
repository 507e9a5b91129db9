"""The SDO server of one node: expedited and segmented upload and download (CiA 301 §7.2.4).

One transfer at a time, as CiA 301 allows one client per server channel; a new initiate request
abandons an unfinished segmented transfer. Block transfer is answered with abort 0x05040001.
Access, range and state checks are the object dictionary's (`SdoAbortError` carries the code).
"""

from dataclasses import dataclass

from drivers.codec import sdo, sdo_abort
from drivers.codec.frame import Frame, FrameError
from plant_emulator.firmware.object_dictionary import ObjectDictionary, SdoAbortError


@dataclass(slots=True)
class _Upload:
    index: int
    subindex: int
    data: bytes
    offset: int
    toggle: int


@dataclass(slots=True)
class _Download:
    index: int
    subindex: int
    size: int | None
    received: bytearray
    toggle: int


class SdoServer:
    """Answers SDO requests (0x600 + node) with responses (0x580 + node) from a dictionary."""

    def __init__(self, node: int, od: ObjectDictionary) -> None:
        self.node = node
        self.request_cob_id = sdo.SDO_REQUEST_BASE + node
        self._od = od
        self._transfer: _Upload | _Download | None = None

    def reset(self) -> None:
        """Forget an unfinished transfer (NMT reset)."""
        self._transfer = None

    def on_request(self, frame: Frame) -> Frame | None:
        """The response to one request frame; None where CiA 301 sends none (client abort,
        a frame that is not an SDO request)."""
        try:
            request = sdo.decode_request(frame)
        except FrameError:
            if len(frame.data) != 8:
                return None  # not an SDO frame at all: nothing to answer
            self._transfer = None
            return sdo.abort(self.node, 0, 0, sdo_abort.UNKNOWN_COMMAND)
        if isinstance(request, sdo.InitiateUpload):
            return self._initiate_upload(request.index, request.subindex)
        if isinstance(request, sdo.InitiateDownload):
            return self._initiate_download(request, size_indicated=bool(frame.data[0] & 0x01))
        if isinstance(request, sdo.SegmentRequest):
            return self._upload_segment(request.toggle)
        if isinstance(request, sdo.Segment):
            return self._download_segment(request)
        if isinstance(request, sdo.Abort):
            self._transfer = None
            return None
        self._transfer = None  # block transfer
        return sdo.abort(self.node, 0, 0, sdo_abort.UNKNOWN_COMMAND)

    def _abort(self, index: int, subindex: int, code: int) -> Frame:
        self._transfer = None
        return sdo.abort(self.node, index, subindex, code)

    def _initiate_upload(self, index: int, subindex: int) -> Frame:
        try:
            data = self._od.read_bytes(index, subindex)
        except SdoAbortError as refused:
            return self._abort(index, subindex, refused.code)
        if 0 < len(data) <= sdo.EXPEDITED_MAX:
            self._transfer = None
            return sdo.upload_expedited(self.node, index, subindex, data)
        self._transfer = _Upload(index, subindex, data, 0, 0)
        return sdo.upload_segmented(self.node, index, subindex, len(data))

    def _upload_segment(self, toggle: int) -> Frame:
        transfer = self._transfer
        if not isinstance(transfer, _Upload):
            return self._abort(0, 0, sdo_abort.UNKNOWN_COMMAND)
        if toggle != transfer.toggle:
            return self._abort(transfer.index, transfer.subindex, sdo_abort.TOGGLE_NOT_ALTERNATED)
        chunk = transfer.data[transfer.offset : transfer.offset + sdo.SEGMENT_MAX]
        transfer.offset += len(chunk)
        last = transfer.offset >= len(transfer.data)
        transfer.toggle ^= 1
        if last:
            self._transfer = None
        return sdo.upload_segment(self.node, toggle, chunk, last)

    def _initiate_download(self, request: sdo.InitiateDownload, *, size_indicated: bool) -> Frame:
        index, subindex = request.index, request.subindex
        if request.data is None:
            try:
                self._od.entry(index, subindex)
            except SdoAbortError as refused:
                return self._abort(index, subindex, refused.code)
            self._transfer = _Download(index, subindex, request.size, bytearray(), 0)
            return sdo.download_ack(self.node, index, subindex)
        data = request.data
        if not size_indicated:
            # Expedited without a size: all 4 bytes arrive, the object's own size counts.
            try:
                entry = self._od.entry(index, subindex)
            except SdoAbortError as refused:
                return self._abort(index, subindex, refused.code)
            if entry.dtype.struct is not None:
                data = data[: entry.dtype.struct.size]
        return self._store(index, subindex, data) or sdo.download_ack(self.node, index, subindex)

    def _download_segment(self, segment: sdo.Segment) -> Frame:
        transfer = self._transfer
        if not isinstance(transfer, _Download):
            return self._abort(0, 0, sdo_abort.UNKNOWN_COMMAND)
        if segment.toggle != transfer.toggle:
            return self._abort(transfer.index, transfer.subindex, sdo_abort.TOGGLE_NOT_ALTERNATED)
        transfer.received += segment.data
        transfer.toggle ^= 1
        if not segment.last:
            return sdo.segment_ack(self.node, segment.toggle)
        self._transfer = None
        if transfer.size is not None and transfer.size != len(transfer.received):
            return self._abort(transfer.index, transfer.subindex, sdo_abort.LENGTH_MISMATCH)
        refused = self._store(transfer.index, transfer.subindex, bytes(transfer.received))
        return refused or sdo.segment_ack(self.node, segment.toggle)

    def _store(self, index: int, subindex: int, data: bytes) -> Frame | None:
        """Write data; the abort frame when refused, None when stored."""
        try:
            self._od.write_bytes(index, subindex, data)
        except SdoAbortError as refused:
            return self._abort(index, subindex, refused.code)
        return None
