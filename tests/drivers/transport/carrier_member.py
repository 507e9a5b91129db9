"""A separate process on the local carrier, for the carrier's process tests.

``python carrier_member.py member KEY=VALUE…`` joins channel ``test`` of ``rcm_virtual`` with
those bus arguments (e.g. ``directory=…``), prints ``ready <pid> <socket file>`` once its
constructor has returned, then reads frames (python-can ``recv``). The first frame with id
``0x200`` (a probe) makes it print ``probe``; a frame with id ``0x7FF`` makes it print
``summary <json>`` — every frame's data as a little-endian counter, per id, and its bus's
``stats`` — and exit. It also exits after 60 s without a frame.

``python carrier_member.py lock DIR`` takes the :class:`MasterLock` of channel ``test`` in
``DIR``, prints ``locked <pid>``, releases it (``close()``) on a line ``close`` on stdin and
prints ``released``, and exits at the end of stdin.
"""

import json
import os
import sys

import can

PROBE_ID = 0x200
STOP_ID = 0x7FF
IDLE_TIMEOUT = 60.0  # s: the test died, do not linger


def member(arguments: list[str]) -> int:
    kwargs = dict(argument.split("=", 1) for argument in arguments)
    frames: dict[str, list[int]] = {}
    probed = False
    with can.Bus(interface="rcm_virtual", channel="test", **kwargs) as bus:
        print("ready", os.getpid(), bus._carrier.path, flush=True)
        while (msg := bus.recv(IDLE_TIMEOUT)) is not None:
            if msg.arbitration_id == STOP_ID:
                break
            if msg.arbitration_id == PROBE_ID and not probed:
                probed = True
                print("probe", flush=True)
            frames.setdefault(hex(msg.arbitration_id), []).append(
                int.from_bytes(msg.data, "little")
            )
        stats = bus.stats
        summary = {
            "frames": frames,
            "drops_seen": stats.drops_seen,
            "frames_received": stats.frames_received,
            "reorders_seen": stats.reorders_seen,
            "frames_undelivered": stats.frames_undelivered,
        }
        print("summary", json.dumps(summary), flush=True)
    return 0


def lock(directory: str) -> int:
    from drivers.transport.local_carrier import MasterLock

    master = MasterLock("test", directory=directory)
    print("locked", os.getpid(), flush=True)
    for line in sys.stdin:
        if line.strip() == "close":
            master.close()
            print("released", flush=True)
    return 0


if __name__ == "__main__":
    command, *rest = sys.argv[1:]
    sys.exit(member(rest) if command == "member" else lock(*rest))
