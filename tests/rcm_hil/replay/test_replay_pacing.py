"""The pacer on a fake clock: due times counted from the start, never from the previous send."""

import pytest

from rcm_hil.replay.pacing import Pacer


class FakeClock:
    """A monotonic ns clock that a sleep moves on by what was asked plus an overshoot, and
    that every read moves on by ``tick`` (the spin)."""

    def __init__(self, overshoot: int = 0, tick: int = 1_000) -> None:
        self.now = 1_000_000_000
        self.overshoot = overshoot
        self.tick = tick
        self.sleeps: list[float] = []

    def clock(self) -> int:
        self.now += self.tick
        return self.now

    def sleep(self, seconds: float) -> None:
        self.sleeps.append(seconds)
        self.now += round(seconds * 1e9) + self.overshoot


def pacer(fake: FakeClock, rate: float = 1.0, **kwargs) -> Pacer:
    return Pacer(fake.now, rate, spin=300_000, clock=fake.clock, sleep=fake.sleep, **kwargs)


def test_each_wait_ends_at_its_due_time_after_the_start_however_late_the_previous_one():
    fake = FakeClock(overshoot=200_000)  # every sleep 0.2 ms late: less than the spin
    p = pacer(fake)
    start = fake.now
    for due in range(1_000_000, 50_000_000, 1_000_000):
        at = p.wait(due)
        assert 0 <= at - (start + due) <= fake.tick  # no drift accumulates


def test_a_late_send_costs_only_itself():
    fake = FakeClock()
    p = pacer(fake)
    start = fake.now
    p.wait(1_000_000)
    fake.now += 5_000_000  # a put that blocked for 5 ms
    late = p.wait(2_000_000)
    assert late - start > 2_000_000 and not fake.sleeps[1:]  # at once, no sleep
    assert 0 <= p.wait(10_000_000) - (start + 10_000_000) <= fake.tick


def test_rate_scales_the_timeline_and_rate_0_never_waits():
    fake = FakeClock()
    assert pacer(fake, rate=2.0).at(10_000_000) == fake.now + 5_000_000
    fast = pacer(fake, rate=0.0)
    before = len(fake.sleeps)
    fast.wait(10**12)
    assert len(fake.sleeps) == before


def test_a_long_gap_sleeps_in_slices_and_gives_up_when_stopped():
    fake = FakeClock()
    p = pacer(fake, stopped=lambda: len(fake.sleeps) >= 3)  # Ctrl-C during the third slice
    at = p.wait(10 * 1_000_000_000)  # a 10 s gap
    assert len(fake.sleeps) == 3 and max(fake.sleeps) <= 0.1
    assert at < p.at(10 * 1_000_000_000)


@pytest.mark.parametrize("rate", [-1.0, float("inf"), float("nan")])
def test_a_rate_that_is_no_speed_is_refused(rate):
    with pytest.raises(ValueError, match="rate"):
        Pacer(0, rate)


def test_restart_moves_the_timeline_so_that_a_due_time_is_now():
    fake = FakeClock()
    p = pacer(fake)
    fake.now += 7_000_000  # the first instant took 7 ms to send
    moved = p.restart(0)
    assert 0 <= moved.at(1_000_000) - (fake.now + 1_000_000) <= fake.tick
    assert pacer(fake, rate=2.0).restart(4_000_000).at(4_000_000) == fake.now
