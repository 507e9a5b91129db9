"""`rcm-hil validate`: check a configuration without running anything."""

import argparse

from rcm_hil.cli.common import add_config_arguments, load_config
from rcm_hil.supervisor.bus_budget import CIA_GUIDELINE, check_bus_budget
from rcm_hil.supervisor.run import check_approach
from rcm_hil.trajectories.envelope import check_envelope
from rcm_hil.trajectories.registry import build_trajectory


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("validate", help="check a configuration strictly, run nothing")
    add_config_arguments(parser)
    parser.set_defaults(handler=main)


def main(args: argparse.Namespace) -> int:
    config = load_config(args)
    trajectory = build_trajectory(config.trajectory)
    check_envelope(
        trajectory, config.duration, config.envelope, (config.safety.q_min, config.safety.q_max)
    )
    check_approach(trajectory, config.approach)
    load = check_bus_budget(config)
    note = " (above the CiA 70 % planning guideline)" if load > CIA_GUIDELINE else ""
    print(f"{args.config}: valid; worst-case bus load {load:.1%} of each cycle{note}")
    return 0
