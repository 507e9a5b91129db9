"""`rcm-hil record`: the recorder alone, Zenoh → MCAP, until SIGINT/SIGTERM or the run ends."""

import argparse
from pathlib import Path

from rcm_hil.recording.recorder import RecorderConfig, run_recorder


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("record", help="record a run's telemetry and CAN frames to MCAP")
    parser.add_argument("--endpoint", required=True,
                        help="Zenoh endpoint of the run, e.g. unixsock-stream/PATH")
    parser.add_argument("--run-id", required=True, help="the run's id (key space rcm/<id>/…)")
    parser.add_argument("--out", type=Path, required=True, help="MCAP file to write")
    parser.add_argument("--listen", action="store_true",
                        help="listen on the endpoint (router) instead of connecting to it")
    parser.add_argument("--can-interface", metavar="INTERFACE",
                        help="also record every frame of this python-can bus, joined as a "
                             "member: rcm_virtual (the run's virtual bus), socketcan, …")
    parser.add_argument("--can-channel", metavar="CHANNEL",
                        help="its channel, e.g. bench or can0")
    parser.add_argument("--flush-interval", type=float, default=RecorderConfig.flush_interval,
                        metavar="S", help="close a chunk at least this often, s")
    parser.set_defaults(handler=main)


def main(args: argparse.Namespace) -> int:
    stats = run_recorder(
        args.endpoint,
        args.run_id,
        args.out,
        mode="router" if args.listen else "client",
        config=RecorderConfig(flush_interval=args.flush_interval),
        stop_when_lost=("supervisor",),
        stop_at_end_of=("controller",),
        can_bus=(args.can_interface, args.can_channel) if args.can_interface else None,
    )
    print(f"recorded {stats.messages} messages to {stats.path}, lost {stats.lost}", flush=True)
    return 0
