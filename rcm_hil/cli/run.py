"""`rcm-hil run`: the controller under test against the (emulated) RCM, recorded to MCAP."""

import argparse
import dataclasses
from pathlib import Path

from bench_common.clock import CLOCK_MODES
from drivers.transport.virtual_bus import INTERFACE_NAME as VIRTUAL_INTERFACE
from rcm_hil.cli.common import add_config_arguments, component_override, load_config
from rcm_hil.cli.progress import ProgressBar
from rcm_hil.config.bench import BenchConfig
from rcm_hil.config.errors import ConfigError
from rcm_hil.supervisor.run import RunStart, run_bench
from rcm_hil.supervisor.summary import format_summary

VIRTUAL = "virtual"
FAULTS_FOLDER = "faults"  # beside the configuration: one campaign file per fault


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("run", help="run the bench once and print its summary")
    add_config_arguments(parser)
    parser.add_argument(
        "--bus",
        default=None,
        help="'virtual' (the bench's cross-process virtual bus, emulated drives) or a "
        "python-can interface for real drives, e.g. socketcan",
    )
    parser.add_argument("--channel", help="CAN channel, e.g. can0 or vcan0")
    parser.add_argument(
        "--emulate",
        action="store_true",
        help="start the emulator also on a non-virtual bus (e.g. vcan0)",
    )
    parser.add_argument(
        "--allow-hardware",
        action="store_true",
        help="run on an interface other than the bench's virtual bus (real "
        "drives; vcan too), at the profiles' commissioning torque limit",
    )
    parser.add_argument("--clock", choices=CLOCK_MODES)
    parser.add_argument("--duration", type=float, metavar="S", help="run length, s")
    parser.add_argument(
        "--controller",
        metavar="NAME",
        help="pid, smc, fsmcc or a controller another package declares "
        "(entry-point group rcm_hil.controllers)",
    )
    parser.add_argument("--trajectory", metavar="NAME", help="sinusoid, multisine, quintic, …")
    parser.add_argument("--out", type=Path, metavar="PATH", help="MCAP file (default: logs/…)")
    parser.add_argument(
        "--faults",
        metavar="NAME",
        help="a fault campaign file, configs/faults/NAME.yaml (the faults: "
        "section), e.g. node_silent",
    )
    parser.add_argument(
        "--inject",
        action="append",
        default=[],
        metavar="SPEC",
        help="inject faults into the virtual bus (repeatable), e.g. "
        "'drop:probability=0.02,from=drives;seed=7' (see faults: in the configuration)",
    )
    parser.set_defaults(handler=main)


def overrides_of(args: argparse.Namespace) -> list[str]:
    """The command-line options as configuration overrides."""
    extra = []
    if args.bus == VIRTUAL:
        extra += ["bus.interface=rcm_virtual", "bus.emulate=true"]
    elif args.bus is not None:
        extra += [f"bus.interface={args.bus}", f"bus.emulate={str(args.emulate).lower()}"]
    if args.channel:
        extra.append(f"bus.channel={args.channel}")
    if args.clock:
        extra.append(f"clock.mode={args.clock}")
    if args.duration is not None:
        # Tagged: YAML 1.1 reads 1e-09 (a float's repr without a dot) as a string.
        extra.append(f"duration=!!float {args.duration!r}")
    if args.controller:
        extra.append(component_override("controller", args.controller, args.config, "controllers"))
    if args.trajectory:
        extra.append(component_override("trajectory", args.trajectory, args.config, "trajectories"))
    if args.faults:
        folder = args.config.parent / FAULTS_FOLDER
        if not (folder / f"{args.faults}.yaml").is_file():
            known = ", ".join(sorted(p.stem for p in folder.glob("*.yaml"))) or "none"
            raise ConfigError("--faults", "", f"no {folder / args.faults}.yaml (known: {known})")
        extra.append(f"faults={{include: {FAULTS_FOLDER}/{args.faults}.yaml}}")
    return extra


def start_line(start: RunStart) -> str:
    """What a run is about to do, and how to watch its bus."""
    line = f"run {start.run_id}: bus {start.interface} {start.channel!r}"
    if start.interface == VIRTUAL_INTERFACE:
        line += f" (watch: python -m can.logger -i {VIRTUAL_INTERFACE} -c {start.channel})"
    return f"{line}; recording to {start.mcap_path}"


def with_injected(config: BenchConfig, specs: list[str]) -> BenchConfig:
    """``config`` with the faults of every ``--inject`` SPEC added, checked as the
    configuration's own are (:class:`BenchConfig`: e.g. faults only on the virtual bus).

    :raises ConfigError: a SPEC that is not a fault plan, or faults the configuration refuses."""
    faults = config.faults
    try:
        for spec in specs:
            faults = faults.with_spec(spec)
        return dataclasses.replace(config, faults=faults)
    except ValueError as exc:
        raise ConfigError("--inject", "", str(exc)) from None


def main(args: argparse.Namespace) -> int:
    config = with_injected(load_config(args, overrides_of(args)), args.inject)
    with ProgressBar(config.duration) as progress:
        # Flushed at once: the log of a run that is killed still names it.
        report = run_bench(
            config,
            args.out,
            progress,
            lambda start: print(start_line(start), flush=True),
            allow_hardware=args.allow_hardware,
        )
    print(format_summary(report, config))
    return report.exit_code
