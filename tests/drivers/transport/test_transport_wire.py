"""Bit lengths and bus load of classical CAN (golden values from cia402.md "Timing facts")."""

import pytest

from drivers.transport.wire import (
    BusLoadError,
    FrameShape,
    bus_load,
    frame_bits,
    wire_time,
)


def test_eight_byte_standard_frame_is_111_to_135_bits() -> None:
    assert frame_bits(8, worst_case_stuffing=False) == 111
    assert frame_bits(8) == 135


def test_sync_frame_is_47_to_55_bits() -> None:
    assert frame_bits(0, worst_case_stuffing=False) == 47
    assert frame_bits(0) == 55


def test_extended_eight_byte_frame_is_131_to_160_bits() -> None:
    # 29-bit format: SRR, IDE, 18 more id bits and r1 add 20 bits, 54 + 64 stuffable bits.
    assert frame_bits(8, extended=True, worst_case_stuffing=False) == 131
    assert frame_bits(8, extended=True) == 160


def test_each_data_byte_adds_eight_bits_and_up_to_two_stuff_bits() -> None:
    unstuffed = [frame_bits(n, worst_case_stuffing=False) for n in range(9)]
    assert unstuffed == [47 + 8 * n for n in range(9)]
    stuffed = [frame_bits(n) for n in range(9)]
    assert stuffed == [47 + 8 * n + (33 + 8 * n) // 4 for n in range(9)]


def test_remote_frame_has_no_data_field_whatever_its_dlc() -> None:
    assert frame_bits(8, remote=True) == frame_bits(0)


@pytest.mark.parametrize("dlc", [-1, 9, 64])
def test_dlc_beyond_classical_can_is_refused(dlc: int) -> None:
    with pytest.raises(ValueError, match="dlc"):
        frame_bits(dlc)
    with pytest.raises(ValueError, match="dlc"):
        FrameShape(dlc)


def test_wire_time_at_1_mbit() -> None:
    assert wire_time(135, 1_000_000) == pytest.approx(135e-6)
    with pytest.raises(ValueError):
        wire_time(135, 0)


CST_CYCLE = [FrameShape(0)] + [FrameShape(4)] * 3 + [FrameShape(8)] * 3


def test_bus_load_of_the_default_cst_cycle_at_1_khz() -> None:
    # SYNC 55 + 3 RPDO (4 bytes) 95 + 3 TPDO (8 bytes) 135 = 745 bits worst case.
    assert bus_load(CST_CYCLE, 1_000_000, 1e-3) == pytest.approx(0.745)
    assert bus_load(CST_CYCLE, 1_000_000, 1e-3, worst_case_stuffing=False) == pytest.approx(0.617)


def test_bus_load_refuses_a_cycle_that_cannot_fit() -> None:
    with pytest.raises(BusLoadError, match="745 bits"):
        bus_load(CST_CYCLE, 500_000, 1e-3)


def test_bus_load_refuses_a_cycle_beyond_the_given_limit() -> None:
    with pytest.raises(BusLoadError, match="limit 70%"):
        bus_load(CST_CYCLE, 1_000_000, 1e-3, max_load=0.7)
    assert bus_load(CST_CYCLE, 1_000_000, 2e-3, max_load=0.7) == pytest.approx(0.3725)
