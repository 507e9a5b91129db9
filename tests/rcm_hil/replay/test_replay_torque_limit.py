"""Holding RPDO1 target torques to a limit, on byte-literal frames (CiA 402: RPDO1 = 0x200 +
node, controlword 0x6040 u16 then target torque 0x6071 i16, little endian)."""

from drivers.codec.frame import Frame
from rcm_hil.replay.torque_limit import is_rpdo1, limit_torque


def test_a_torque_beyond_the_limit_is_held_to_it_and_the_controlword_kept():
    # node 5, controlword 0x000F, +1000 ‰ (0x03E8) → +100 ‰ (0x0064)
    assert limit_torque(Frame(0x205, bytes.fromhex("0f00e803")), 100) == (
        Frame(0x205, bytes.fromhex("0f006400")),
        True,
    )
    # node 7, −1000 ‰ (0xFC18) → −100 ‰ (0xFF9C)
    assert limit_torque(Frame(0x207, bytes.fromhex("0f0018fc")), 100) == (
        Frame(0x207, bytes.fromhex("0f009cff")),
        True,
    )


def test_a_torque_within_the_limit_and_other_frames_go_unchanged():
    within = Frame(0x206, bytes.fromhex("0f006400"))  # +100 ‰ exactly
    assert limit_torque(within, 100) == (within, False)
    for other in (
        Frame(0x080, b""),
        Frame(0x305, bytes.fromhex("10270000")),  # SYNC, RPDO2
        Frame(0x605, bytes.fromhex("2f00160000000000")),
        Frame(0x000, b"\x81\x05"),
    ):
        assert not is_rpdo1(other)
        assert limit_torque(other, 0) == (other, False)
