"""Which python-can interfaces reach hardware: every one but the bench's own virtual bus."""

VIRTUAL_INTERFACE = "rcm_virtual"


def is_hardware(interface: str) -> bool:
    """Whether frames on `interface` may reach real drives (vcan included: it can be bridged)."""
    return interface != VIRTUAL_INTERFACE
