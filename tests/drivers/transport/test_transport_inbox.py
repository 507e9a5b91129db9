"""The bus's receive hand-over: order, timeouts, and a timed wait that signals cannot break."""

import os
import signal
import threading
import time

import pytest

from drivers.transport.inbox import Inbox


def test_items_come_out_in_order_and_an_empty_wait_times_out() -> None:
    inbox: Inbox[int] = Inbox()
    for n in range(3):
        inbox.put(n)
    assert [inbox.get(0.0) for _ in range(3)] == [0, 1, 2]
    assert inbox.get(0.01) is None
    assert inbox.get(0.0) is None


def test_a_put_from_another_thread_wakes_the_reader() -> None:
    inbox: Inbox[str] = Inbox()
    threading.Timer(0.05, inbox.put, args=("frame",)).start()
    assert inbox.get(5.0) == "frame"


def test_puts_while_nobody_waits_are_all_kept() -> None:
    inbox: Inbox[int] = Inbox()
    writers = [
        threading.Thread(target=lambda k=k: [inbox.put(k * 100 + i) for i in range(100)])
        for k in range(4)
    ]
    for w in writers:
        w.start()
    for w in writers:
        w.join()
    got = []
    while (item := inbox.get(0.0)) is not None:
        got.append(item)
    assert sorted(got) == sorted(k * 100 + i for k in range(4) for i in range(100))


@pytest.mark.timeout(30)
def test_signals_during_timed_waits_never_make_them_wait_forever() -> None:
    # queue.SimpleQueue.get(timeout) of CPython 3.11 hangs here (a signal past its deadline);
    # pytest-timeout fails the test if this one ever does.
    hits = []
    previous = signal.signal(signal.SIGUSR1, lambda *_: hits.append(1))
    done = threading.Event()

    def pester() -> None:
        while not done.is_set():
            os.kill(os.getpid(), signal.SIGUSR1)
            time.sleep(0.0007)

    pesterer = threading.Thread(target=pester, daemon=True)
    pesterer.start()
    inbox: Inbox[int] = Inbox()
    try:
        results = [inbox.get(0.0005) for _ in range(3000)]
    finally:
        done.set()
        pesterer.join()
        signal.signal(signal.SIGUSR1, previous)
    assert results == [None] * 3000
    assert hits  # the waits were interrupted, and each came back
