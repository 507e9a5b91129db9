"""What the drive inspection names from raw values: error register bits and error codes."""

from rcm_hil.drives.inspection import error_meaning, register_bits


def test_error_register_bits_are_named_bit_0_first():
    # CiA 301 §7.5.2.2: 0x11 = generic + communication (a heartbeat EMCY); 0x81 manufacturer.
    assert register_bits(0x11) == ["generic", "communication"]
    assert register_bits(0x81) == ["generic", "manufacturer"]
    assert register_bits(0x00) == []
    assert register_bits(None) == []


def test_error_meaning_of_a_code_and_of_none():
    assert error_meaning(0x8611) == "following error"
    assert error_meaning(0) is None
