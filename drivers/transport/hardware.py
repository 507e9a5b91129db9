"""Which python-can interfaces reach hardware: every one but the bench's own virtual bus."""

from drivers.transport.virtual_bus import INTERFACE_NAME as VIRTUAL_INTERFACE


def is_hardware(interface: str) -> bool:
    """Whether frames on `interface` may reach real drives (vcan included: it can be bridged)."""
    return interface != VIRTUAL_INTERFACE
