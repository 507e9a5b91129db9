"""Counting lost messages by gaps in their sequence numbers."""

from collections.abc import Mapping
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class StreamCount:
    """What one sequence-numbered stream delivered: messages received and lost."""

    received: int
    lost: int


def total_lost(counts: Mapping[str, StreamCount]) -> int:
    """Messages lost over all streams of ``counts`` (:meth:`SeqGapCounter.counts`)."""
    return sum(count.lost for count in counts.values())


class SeqGapCounter:
    """Received and lost messages per stream (a topic, or a CAN channel and sender).

    Sequence numbers start at 0 for every stream, so what was sent before the recorder
    subscribed counts as lost too: the recording does not hold it; a stream :meth:`join`-ed
    (a bus the recorder joined as one more member) counts from its first message instead.
    ``lost`` is ``highest seq + 1 − first − received``, so a message that arrives late fills its
    gap instead of counting as both lost and received. One thread adds (the recorder's
    writer); :meth:`counts` may be called from any thread meanwhile: it never fails, and it is
    exact once the adding has stopped.
    """

    def __init__(self) -> None:
        self._received: dict[str, int] = {}
        self._next: dict[str, int] = {}
        self._first: dict[str, int] = {}  # the first seq counted, where not 0 (join)

    def add(self, stream: str, first_seq: int, count: int = 1) -> None:
        """Record ``count`` messages numbered ``first_seq`` … ``first_seq + count − 1``."""
        self._received[stream] = self._received.get(stream, 0) + count
        self._next[stream] = max(self._next.get(stream, 0), first_seq + count)

    def join(self, stream: str, first_seq: int) -> None:
        """Count ``stream`` from ``first_seq`` on, if it is new: what its sender sent before
        this receiver joined (a bus member's frames from before the recorder) is not lost."""
        if stream not in self._next:
            self._next[stream] = self._first[stream] = first_seq
            self._received.setdefault(stream, 0)

    def expect(self, stream: str, total: int) -> None:
        """The sender says it sent ``total`` messages (seq 0 … total − 1) on ``stream``: what
        never arrived at the tail counts as lost too."""
        self._received.setdefault(stream, 0)
        self._next[stream] = max(self._next.get(stream, 0), total)

    def counts(self) -> dict[str, StreamCount]:
        """Stream → counts so far, streams in the order first seen."""
        # list() copies the items at once (no Python code runs meanwhile), so a stream added
        # by the writer during the loop cannot break it.
        first = self._first
        return {
            stream: StreamCount(
                received, max(0, self._next.get(stream, 0) - first.get(stream, 0) - received)
            )
            for stream, received in list(self._received.items())
        }
