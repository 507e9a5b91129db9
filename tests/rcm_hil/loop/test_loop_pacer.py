"""Realtime pacing on an injected clock: sleeps to the grid, late cycles skip ahead."""

from rcm_hil.loop.pacer import LockstepPacer, RealtimePacer

# Binary fractions throughout, so every expected time is exact.
PERIOD = 0.5


class FakeTime:
    """A monotonic clock that only moves when the code under test sleeps or a cycle 'works'."""

    def __init__(self, now: float) -> None:
        self.now = now
        self.sleeps: list[float] = []

    def clock(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        assert seconds >= 0.0
        self.sleeps.append(seconds)
        self.now += seconds

    def work(self, seconds: float) -> None:
        self.now += seconds


def started_pacer(t0: float = 10.0) -> tuple[RealtimePacer, FakeTime]:
    fake = FakeTime(t0)
    pacer = RealtimePacer(PERIOD, clock=fake.clock, sleep=fake.sleep)
    pacer.start()
    return pacer, fake


def test_on_time_cycles_sleep_exactly_to_the_grid():
    pacer, fake = started_pacer()
    starts = []
    for work in (0.125, 0.25, 0.0, 0.375):
        fake.work(work)
        assert pacer.wait_next() is False
        starts.append(fake.now)
    assert starts == [10.5, 11.0, 11.5, 12.0]
    assert fake.sleeps == [0.375, 0.25, 0.5, 0.125]


def test_a_cycle_ending_exactly_on_the_grid_is_not_late():
    pacer, fake = started_pacer()
    fake.work(PERIOD)
    assert pacer.wait_next() is False
    assert fake.now == 10.5
    fake.work(0.25)
    assert pacer.wait_next() is False
    assert fake.now == 11.0


def test_a_late_cycle_starts_at_once_and_the_next_waits_for_the_following_grid_point():
    pacer, fake = started_pacer()
    fake.work(0.625)  # due at 10.5, done at 10.625
    assert pacer.wait_next() is True
    assert fake.sleeps == []  # no waiting when already late
    # No catching up: the missed point 11.0 is not run back to back, the next start is 11.0
    # only because it is the first grid point after 10.625.
    fake.work(0.125)
    assert pacer.wait_next() is False
    assert fake.now == 11.0
    assert fake.sleeps == [0.25]


def test_a_cycle_late_by_several_periods_skips_every_missed_grid_point():
    pacer, fake = started_pacer()
    fake.work(1.625)  # due at 10.5; 11.0, 11.5 and 11.625 passed
    assert pacer.wait_next() is True
    assert pacer.wait_next() is False  # the next start is 12.0, not 11.0 or 11.5
    assert fake.now == 12.0
    assert fake.sleeps == [0.375]
    fake.work(0.25)
    assert pacer.wait_next() is False
    assert fake.now == 12.5


def test_start_anchors_the_grid_at_the_clock_of_start():
    pacer, fake = started_pacer(t0=3.0)
    assert pacer.wait_next() is False
    assert fake.now == 3.5


def test_lockstep_never_waits_and_is_never_late():
    pacer = LockstepPacer()
    pacer.start()
    assert [pacer.wait_next() for _ in range(3)] == [False, False, False]
