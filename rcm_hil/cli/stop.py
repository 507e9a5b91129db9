"""`rcm-hil stop`: end a running run from another terminal, as a protective stop (as Ctrl-C
in the run's own terminal)."""

import argparse

from rcm_hil.cli.common import check_run_id, number
from rcm_hil.config.errors import ConfigError
from rcm_hil.supervisor.operator_stop import local_endpoints, requester, search_place, stop_runs


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser(
        "stop",
        help="end a running run as a protective stop (an operator stop)",
        description="Puts an operator stop on the run's Zenoh key rcm/<run-id>/stop and waits "
        "until the run has ended. Without --endpoint it finds this user's runs on "
        "this machine by their router sockets in the runtime directory "
        "(<runtime dir>/<run-id>/zenoh.sock); without --run-id it stops every "
        "live run it finds.",
    )
    parser.add_argument("--run-id", metavar="ID", help="the run to stop (default: every run)")
    parser.add_argument(
        "--endpoint", metavar="E", help="the run's Zenoh router, e.g. unixsock-stream/PATH"
    )
    parser.add_argument(
        "--wait",
        type=number(float, above_zero=True),
        default=30.0,
        metavar="S",
        help="how long to wait for the run to end, s (default 30)",
    )
    parser.set_defaults(handler=main)


def main(args: argparse.Namespace) -> int:
    if args.run_id is not None:
        check_run_id(args.run_id)
    endpoints = [args.endpoint] if args.endpoint else local_endpoints(args.run_id)
    found, alive = stop_runs(endpoints, args.run_id, requester(), args.wait, print)
    if not found:
        raise ConfigError(
            search_place(args.run_id, args.endpoint),
            "",
            f"no live run{f' {args.run_id}' if args.run_id else ''} found",
        )
    for run in alive:
        print(f"run {run.run_id}: still running {args.wait:g} s after the stop was sent")
    return 1 if alive else 0
