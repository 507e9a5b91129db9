"""A separate process on the virtual bus: echoes every frame back with its id + 1.

Run as ``python echo_peer.py KEY=VALUE…`` (the bus's arguments, e.g. ``endpoint=…`` or
``directory=…``); prints ``ready`` once it listens for frames and
exits on a frame with id 0x7FF or after 5 s without traffic.
"""

import sys

import can

STOP_ID = 0x7FF
IDLE_TIMEOUT = 5.0  # s


def main(arguments: list[str]) -> int:
    kwargs = dict(argument.split("=", 1) for argument in arguments)
    with can.Bus(interface="rcm_virtual", channel="test", **kwargs) as bus:
        print("ready", bus.mode, flush=True)
        while (msg := bus.recv(IDLE_TIMEOUT)) is not None and msg.arbitration_id != STOP_ID:
            bus.send(
                can.Message(
                    arbitration_id=msg.arbitration_id + 1,
                    is_extended_id=msg.is_extended_id,
                    data=msg.data,
                )
            )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
