"""What a canopen-library master writes to an emulated drive in the tests that use canopen."""

import canopen


def map_position_velocity_tpdo1(node: canopen.RemoteNode) -> None:
    """Map the node's TPDO1 to position actual and velocity actual (0x6064, 0x606C) on every
    SYNC, as the bench does, and set its heartbeat to every 20 ms (0x1017), with the
    SDO downloads a master makes (CiA 301: disable the PDO, map, re-enable)."""
    sdo = node.sdo
    sdo.download(0x1800, 1, (0x80000185).to_bytes(4, "little"))
    sdo.download(0x1A00, 0, b"\x00")
    sdo.download(0x1A00, 1, (0x60640020).to_bytes(4, "little"))
    sdo.download(0x1A00, 2, (0x606C0020).to_bytes(4, "little"))
    sdo.download(0x1A00, 0, b"\x02")
    sdo.download(0x1800, 2, b"\x01")
    sdo.download(0x1800, 1, (0x185).to_bytes(4, "little"))
    sdo.download(0x1017, 0, (20).to_bytes(2, "little"))
