"""A delay line: hands items to a callback when their time has come, on one worker thread.

The virtual bus uses it for frames the fault injector delays. The worker sleeps on a
condition until the earliest deadline (no polling) and starts only when first needed.
"""

import heapq
import itertools
import threading
import time
from collections.abc import Callable
from typing import Generic, TypeVar

T = TypeVar("T")


class DelayLine(Generic[T]):
    """Calls ``deliver(item)`` once ``delay`` seconds after :meth:`put`, in deadline order.

    Items still pending at :meth:`close` are discarded, like frames on a wire that is cut.
    """

    def __init__(self, deliver: Callable[[T], None], name: str = "delay-line") -> None:
        self._deliver = deliver
        self._name = name
        self._heap: list[tuple[float, int, T]] = []
        # Ties on the deadline keep put order.
        self._order = itertools.count()
        self._cond = threading.Condition()
        self._thread: threading.Thread | None = None
        self._closed = False

    def put(self, delay: float, item: T) -> None:
        """Deliver ``item`` after ``delay`` seconds (monotonic clock)."""
        with self._cond:
            if self._closed:
                return
            heapq.heappush(self._heap, (time.monotonic() + delay, next(self._order), item))
            if self._thread is None:
                self._thread = threading.Thread(target=self._run, name=self._name, daemon=True)
                self._thread.start()
            self._cond.notify()

    def close(self) -> None:
        """Stop the worker and discard what is pending; idempotent."""
        with self._cond:
            self._closed = True
            self._heap.clear()
            self._cond.notify()
            thread = self._thread
        if thread is not None and thread is not threading.current_thread():
            thread.join()

    def _run(self) -> None:
        while True:
            with self._cond:
                while not self._closed and (not self._heap or self._heap[0][0] > time.monotonic()):
                    timeout = self._heap[0][0] - time.monotonic() if self._heap else None
                    self._cond.wait(timeout)
                if self._closed:
                    return
                _, _, item = heapq.heappop(self._heap)
            self._deliver(item)
