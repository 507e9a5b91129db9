"""A hand-over of items from one thread to one reader, with a timed wait that signals cannot
break.

`queue.SimpleQueue.get(timeout)` of CPython 3.11 waits forever when a signal interrupts it and
its deadline has passed meanwhile (seen: an emulator deaf to SIGTERM); `queue.Queue` is safe
but costs the bus a fifth of its lockstep speed. This is SimpleQueue's own design in Python:
a deque and a lock that is released when there is something to take, whose timed `acquire`
recomputes its deadline after a signal.
"""

import collections
import threading
import time
from typing import Generic, TypeVar

T = TypeVar("T")


class Inbox(Generic[T]):
    """Items in order; many writers, one reader."""

    def __init__(self) -> None:
        self._items: collections.deque[T] = collections.deque()
        self._ready = threading.Lock()
        self._ready.acquire()  # held: nothing to take

    def put(self, item: T) -> None:
        self._items.append(item)
        # try/except, not contextlib.suppress: this runs once per received burst
        try:  # noqa: SIM105
            self._ready.release()
        except RuntimeError:
            pass  # already released: the reader has yet to take what came before

    def get(self, timeout: float | None) -> T | None:
        """The oldest item, waiting up to `timeout` s (None: forever); None when none came."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            try:
                return self._items.popleft()
            except IndexError:
                pass
            if deadline is None:
                self._ready.acquire()
                continue
            remaining = deadline - time.monotonic()
            if remaining <= 0 or not self._ready.acquire(timeout=remaining):
                try:  # an item may have come just as the wait ended
                    return self._items.popleft()
                except IndexError:
                    return None
