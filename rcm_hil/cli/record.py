"""`rcm-hil record`: the recorder alone, Zenoh → MCAP, until SIGINT/SIGTERM or the run ends."""

import argparse
import shutil
import time
from pathlib import Path

from drivers.transport.local_carrier import remove_if_unused
from drivers.transport.runtime_dir import socket_dir
from drivers.transport.virtual_bus import INTERFACE_NAME as VIRTUAL_INTERFACE
from drivers.transport.zenoh_session import endpoint_is_live, unix_socket_path
from rcm_hil.cli.common import check_bus, check_run_id, number
from rcm_hil.config.convert import from_data
from rcm_hil.config.errors import ConfigError
from rcm_hil.recording.output import check_output
from rcm_hil.recording.recorder import RecorderConfig, run_recorder
from rcm_hil.recording.time_base import TimeBase
from rcm_hil.telemetry.liveliness import SUPERVISOR_ROLE

ORPHAN_WAIT_S = 5.0  # s for a killed supervisor's socket to close for good


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("record", help="record a run's telemetry and CAN frames to MCAP")
    parser.add_argument(
        "--endpoint", required=True, help="Zenoh endpoint of the run, e.g. unixsock-stream/PATH"
    )
    parser.add_argument("--run-id", required=True, help="the run's id (key space rcm/<id>/…)")
    parser.add_argument("--out", type=Path, required=True, help="MCAP file to write")
    parser.add_argument(
        "--listen",
        action="store_true",
        help="listen on the endpoint (router) instead of connecting to it",
    )
    parser.add_argument(
        "--can-interface",
        metavar="INTERFACE",
        help="also record every frame of this python-can bus, joined as a "
        "member: rcm_virtual (the run's virtual bus), socketcan, …",
    )
    parser.add_argument("--can-channel", metavar="CHANNEL", help="its channel, e.g. bench or can0")
    parser.add_argument(
        "--flush-interval",
        type=float,
        default=RecorderConfig().flush_interval,
        metavar="S",
        help="close a chunk at least this often, s",
    )
    parser.add_argument(
        "--start-ns",
        type=number(int, above_zero=True),
        metavar="NS",
        help="the run's UTC start (bench time 0), ns since the epoch; default: "
        "from the run's metadata (every log_time is start + bench time)",
    )
    parser.add_argument(
        "--period",
        type=number(float, above_zero=True),
        metavar="S",
        help="the run's control period, s (a CAN frame's bench time counts "
        "SYNCs); default: from the run's metadata",
    )
    parser.set_defaults(handler=main)


def main(args: argparse.Namespace) -> int:
    check_run_id(args.run_id)
    check_output(args.out, "--out")
    config = from_data(RecorderConfig, {"flush_interval": args.flush_interval}, "--flush-interval")
    if args.can_interface is not None:
        check_bus(args.can_interface, args.can_channel, ("--can-interface", "--can-channel"))
    elif args.can_channel is not None:
        raise ConfigError("--can-channel", "", "needs --can-interface")
    if args.period is not None and args.start_ns is None:
        raise ConfigError(
            "--period", "", "needs --start-ns (without both, the run's metadata gives them)"
        )
    stats = run_recorder(
        args.endpoint,
        args.run_id,
        args.out,
        mode="router" if args.listen else "client",
        config=config,
        stop_when_lost=(SUPERVISOR_ROLE,),
        stop_at_end_of=("controller",),
        can_bus=(args.can_interface, args.can_channel) if args.can_interface else None,
        time_base=None if args.start_ns is None else TimeBase(args.start_ns, args.period),
    )
    print(f"recorded {stats.messages} messages to {stats.path}, lost {stats.lost}", flush=True)
    if (
        _remove_orphaned_run_dir(args.endpoint, args.run_id)
        and args.can_interface == VIRTUAL_INTERFACE
    ):
        _remove_orphaned_channel(args.can_channel)
    return 0


def _remove_orphaned_channel(channel: str) -> None:
    """The run's channel, once the killed supervisor's socket there is closed for good (its
    process may still be dying, its threads holding the socket, as its children leave)."""
    deadline = time.monotonic() + ORPHAN_WAIT_S
    while not remove_if_unused(channel) and time.monotonic() < deadline:
        time.sleep(0.05)


def _remove_orphaned_run_dir(endpoint: str, run_id: str) -> bool:
    """A supervisor that was killed cannot remove its run's directory (its Zenoh socket, the
    resolved configuration): the recorder, the last of the run to go, does, once nobody listens
    on the run's endpoint any more. Whether it did (the run was orphaned)."""
    path = unix_socket_path(endpoint)
    if path is None or endpoint_is_live(endpoint):
        return False
    run_dir = Path(path).parent
    if run_dir.name != run_id or run_dir.parent != socket_dir():
        return False
    shutil.rmtree(run_dir, ignore_errors=True)
    return True
