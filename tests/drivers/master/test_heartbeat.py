"""The master's heartbeat producer thread and its per-drive consumer (CiA 301 §7.2.8.3.2)."""

import time

from drivers.codec.frame import Frame
from drivers.codec.nmt import NmtState
from drivers.master.events import BootTimeout, BootUp, HeartbeatLost, HeartbeatSeen
from drivers.master.heartbeat import HeartbeatConsumer, HeartbeatProducer, Liveness


class RecordingPort:
    def __init__(self) -> None:
        self.sent: list[tuple[float, Frame]] = []

    def send(self, frame: Frame) -> None:
        self.sent.append((time.monotonic(), frame))


def test_producer_beats_operational_on_its_schedule_while_the_caller_stalls():
    port = RecordingPort()
    producer = HeartbeatProducer(port, node=1, period=0.02)
    start = time.monotonic()
    producer.start()
    # The calling thread only waits meanwhile, like a stalled control loop.
    deadline = time.monotonic() + 10.0  # a hang check: ten beats take 0.2 s
    while len(port.sent) < 10 and time.monotonic() < deadline:
        time.sleep(0.005)
    producer.stop()
    beats = list(port.sent)
    # 701#05: heartbeat of node 1, NMT state operational; one at start, then every 20 ms.
    assert len(beats) >= 10
    assert {f for _, f in beats} == {Frame(0x701, b"\x05")}
    # On an absolute schedule: beat k never before start + k·period (a busy machine may make
    # it late, never early), and a late one does not push the next ones back.
    assert all(t >= start + k * 0.02 - 1e-3 for k, (t, _) in enumerate(beats))
    assert producer.sent == len(beats) and not producer.running
    producer.stop()  # idempotent
    assert len(port.sent) == len(beats)  # stop() joined the thread: stopped means stopped


def test_consumer_names_a_drive_that_never_boots_once():
    consumer = HeartbeatConsumer(9, boot_timeout=0.5, loss_timeout=0.3)
    consumer.expect_boot(now=10.0)
    assert consumer.check(10.5) is None
    event = consumer.check(10.51)
    assert isinstance(event, BootTimeout) and event.node == 9
    assert "node 9" in event.describe()
    assert consumer.liveness is Liveness.BOOT_TIMEOUT
    assert consumer.check(20.0) is None


def test_loss_timeout_arms_only_with_the_first_heartbeat():
    # Times are binary fractions so that the comparisons are exact.
    consumer = HeartbeatConsumer(5, boot_timeout=0.5, loss_timeout=0.25)
    consumer.expect_boot(now=0.0)
    assert consumer.on_heartbeat(NmtState.BOOTUP, now=0.125) == BootUp(5, 0.125)
    # Booted, producer heartbeat not configured yet: silence is not a loss.
    assert consumer.check(5.0) is None
    assert consumer.on_heartbeat(NmtState.PRE_OPERATIONAL, now=5.0) == HeartbeatSeen(
        5, NmtState.PRE_OPERATIONAL, 5.0
    )
    assert consumer.on_heartbeat(NmtState.PRE_OPERATIONAL, now=5.125) is None  # no change
    assert consumer.check(5.375) is None
    lost = consumer.check(5.5)
    assert lost == HeartbeatLost(5, 0.375, 5.5)
    assert consumer.check(9.0) is None  # latched, reported once


def test_heartbeat_after_a_loss_keeps_the_loss_latched():
    consumer = HeartbeatConsumer(5, boot_timeout=0.5, loss_timeout=0.3)
    consumer.on_heartbeat(NmtState.OPERATIONAL, now=0.0)
    assert isinstance(consumer.check(1.0), HeartbeatLost)
    consumer.on_heartbeat(NmtState.OPERATIONAL, now=1.1)
    assert consumer.liveness is Liveness.LOST
    assert consumer.check(3.0) is None
