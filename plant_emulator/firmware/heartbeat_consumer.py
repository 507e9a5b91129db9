"""The heartbeat consumer of one node: watches the master's heartbeat as 0x1016 configures it.

Each 0x1016 entry is `node << 16 | time in ms` (drivers.codec.nmt; 0 or a time of 0 = not used).
A producer is watched only after its first heartbeat (CiA 301), and a timeout is reported once:
watching starts again with the producer's next heartbeat.
"""

from drivers.cia402 import objects as obj
from drivers.codec.nmt import HEARTBEAT_BASE, HEARTBEAT_TOLERANCE, unpack_consumer_heartbeat
from plant_emulator.firmware.object_dictionary import ObjectDictionary, Value


class HeartbeatConsumer:
    """Deadlines of the heartbeat producers 0x1016 names."""

    def __init__(self, od: ObjectDictionary) -> None:
        self._od = od
        self._timeouts: dict[int, float] = {}  # producer node → timeout, s
        self._deadlines: dict[int, float] = {}  # producer node → monotonic deadline, s
        od.watch(obj.CONSUMER_HEARTBEAT, observer=self._on_config)
        self.reload()

    def reload(self) -> None:
        """Read 0x1016 again and stop watching (NMT reset or a new configuration)."""
        self._timeouts = {}
        subs = int(self._od.get(obj.CONSUMER_HEARTBEAT, 0))
        for subindex in range(1, subs + 1):
            value = int(self._od.get(obj.CONSUMER_HEARTBEAT, subindex))
            node, time_ms = unpack_consumer_heartbeat(value)
            if node and time_ms:
                self._timeouts[node] = time_ms / 1000.0
        self._deadlines = {}

    def _on_config(self, _subindex: int, _value: Value) -> None:
        self.reload()

    def on_heartbeat(self, can_id: int, now: float) -> None:
        """A heartbeat frame (COB-ID 0x700 + node) arrived at `now` (s)."""
        timeout = self._timeouts.get(can_id - HEARTBEAT_BASE)
        if timeout is not None:
            self._deadlines[can_id - HEARTBEAT_BASE] = now + timeout + HEARTBEAT_TOLERANCE

    def expired(self, now: float) -> list[int]:
        """The producers whose heartbeat is overdue at `now` (s), each reported once."""
        late = [node for node, deadline in self._deadlines.items() if now > deadline]
        for node in late:
            del self._deadlines[node]
        return late
