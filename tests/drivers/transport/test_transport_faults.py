"""The fault injector: each kind, its filters and schedule, determinism, the text form."""

import can
import pytest

from drivers.transport.can_errors import CAN_ERR_BUSERROR, CAN_ERR_PROT
from drivers.transport.faults import (
    FaultCounts,
    FaultInjector,
    FaultPlan,
    FaultPlanError,
    FaultRule,
)


def frame(can_id: int = 0x185, data: bytes = b"\x00" * 8) -> can.Message:
    return can.Message(arbitration_id=can_id, is_extended_id=False, data=data)


def run(plan: FaultPlan, frames: list[can.Message]) -> tuple[FaultInjector, list]:
    injector = FaultInjector(plan)
    return injector, [injector.apply(f) for f in frames]


def test_drop_hits_only_the_filtered_ids() -> None:
    plan = FaultPlan((FaultRule("drop", ids=(0x186,)),))
    _, verdicts = run(plan, [frame(0x185), frame(0x186), frame(0x187)])
    assert [len(v.now) for v in verdicts] == [1, 0, 1]


def test_delay_moves_the_frame_to_later() -> None:
    msg = frame()
    _, (verdict,) = run(FaultPlan((FaultRule("delay", delay=0.25),)), [msg])
    assert verdict.now == () and verdict.later == ((0.25, msg),)


def test_duplicate_sends_twice() -> None:
    msg = frame()
    _, (verdict,) = run(FaultPlan((FaultRule("duplicate"),)), [msg])
    assert verdict.now == (msg, msg)


def test_corrupt_flips_exactly_the_given_bit() -> None:
    _, (verdict,) = run(FaultPlan((FaultRule("corrupt", bit=9),)), [frame(data=bytes(4))])
    assert bytes(verdict.now[0].data) == b"\x00\x02\x00\x00"


def test_corrupt_without_bit_flips_one_random_data_bit() -> None:
    _, verdicts = run(FaultPlan((FaultRule("corrupt"),), seed=3), [frame()] * 20)
    for verdict in verdicts:
        flipped = int.from_bytes(verdict.now[0].data, "little")
        assert bin(flipped).count("1") == 1


def test_corrupt_skips_frames_without_data() -> None:
    _, (verdict,) = run(FaultPlan((FaultRule("corrupt"),)), [frame(0x080, b"")])
    assert bytes(verdict.now[0].data) == b""


def test_error_frame_precedes_the_retransmitted_frame() -> None:
    msg = frame()
    _, (verdict,) = run(FaultPlan((FaultRule("error_frame"),)), [msg])
    error, retransmitted = verdict.now
    assert error.is_error_frame and error.arbitration_id == CAN_ERR_PROT | CAN_ERR_BUSERROR
    assert retransmitted is msg


def test_bus_off_loses_the_frame() -> None:
    _, (verdict,) = run(FaultPlan((FaultRule("bus_off"),)), [frame()])
    assert verdict.bus_off and verdict.now == ()


def test_schedule_after_every_count() -> None:
    plan = FaultPlan((FaultRule("drop", after=2, every=3, count=2),))
    injector, verdicts = run(plan, [frame()] * 12)
    dropped = [i for i, v in enumerate(verdicts) if not v.now]
    assert dropped == [2, 5]
    assert injector.counts == FaultCounts(drop=2)


def test_probability_is_deterministic_with_a_seed_and_near_its_value() -> None:
    plan = FaultPlan((FaultRule("drop", probability=0.1),), seed=42)
    first = [not v.now for v in run(plan, [frame()] * 2000)[1]]
    second = [not v.now for v in run(plan, [frame()] * 2000)[1]]
    assert first == second
    assert 150 < sum(first) < 250
    other = [not v.now for v in run(FaultPlan(plan.rules, seed=43), [frame()] * 2000)[1]]
    assert other != first


def test_each_id_draws_from_its_own_stream() -> None:
    # Frames of another id (a heartbeat, a tool's frames) between them do not shift the draws
    # for 0x185: the same frames of 0x185 are hit.
    plan = FaultPlan((FaultRule("drop", probability=0.1),), seed=7)
    alone = [not v.now for v in run(plan, [frame(0x185)] * 500)[1]]
    mixed_frames = [f for _ in range(500) for f in (frame(0x185), frame(0x701, b"\x05"))]
    mixed = [
        not v.now
        for f, v in zip(mixed_frames, run(plan, mixed_frames)[1], strict=True)
        if f.arbitration_id == 0x185
    ]
    assert mixed == alone and any(alone)


def test_first_rule_that_fires_wins() -> None:
    plan = FaultPlan((FaultRule("duplicate", count=1), FaultRule("drop", count=1)))
    injector, verdicts = run(plan, [frame(), frame(), frame()])
    assert [len(v.now) for v in verdicts] == [2, 0, 1]
    assert injector.counts == FaultCounts(duplicate=1, drop=1)


def test_error_frames_sent_by_the_bus_are_never_hit() -> None:
    error = can.Message(arbitration_id=0x40, is_error_frame=True, data=bytes(8))
    _, (verdict,) = run(FaultPlan((FaultRule("drop"),)), [error])
    assert verdict.now == (error,)


def test_text_form() -> None:
    plan = FaultPlan.parse(
        "drop:probability=0.05,ids=0x185/0x186; "
        "delay:delay=0.002,count=3,after=1,every=2;corrupt:bit=3;seed=7"
    )
    assert plan == FaultPlan(
        rules=(
            FaultRule("drop", probability=0.05, ids=(0x185, 0x186)),
            FaultRule("delay", delay=0.002, count=3, after=1, every=2),
            FaultRule("corrupt", bit=3),
        ),
        seed=7,
    )


@pytest.mark.parametrize(
    "text, reason",
    [
        ("explode", "unknown fault kind"),
        ("drop:p=0.5", "'p=0.5' is not one of"),
        ("drop:probability=1.5", "outside 0..1"),
        ("delay", "positive delay"),
        ("drop:delay=0.1", "meaningless"),
        ("drop:bit=2", "needs kind corrupt"),
        ("drop:ids=0xZZ", "not an integer"),
        ("seed=x", "not an integer"),
    ],
)
def test_text_form_errors_name_the_item(text: str, reason: str) -> None:
    with pytest.raises(FaultPlanError, match=reason) as info:
        FaultPlan.parse(text)
    assert text.split(":")[0] in str(info.value)


def test_truncate_leaves_fewer_data_bytes_and_skips_frames_already_that_short():
    injector = FaultInjector(FaultPlan.parse("truncate:ids=0x186;truncate:ids=0x206,length=2"))
    [short] = injector.apply(frame(0x186, bytes(range(8)))).now
    assert (short.dlc, bytes(short.data)) == (7, bytes(range(7)))
    [two] = injector.apply(frame(0x206, b"\x0f\x00\x64\x00")).now
    assert (two.dlc, bytes(two.data)) == (2, b"\x0f\x00")
    [kept] = injector.apply(frame(0x206, b"\x0f\x00")).now  # no shorter than length already
    assert bytes(kept.data) == b"\x0f\x00"
    [sync] = injector.apply(frame(0x186, b"")).now  # no data to take away
    assert sync.dlc == 0
    assert injector.counts.truncate == 2
    with pytest.raises(FaultPlanError, match="length 3 needs kind truncate"):
        FaultPlan.parse("drop:length=3")
