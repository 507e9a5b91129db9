"""What several subcommands share: the configuration file and its overrides, number
options, the bus options' checks, the run id's."""

import argparse
import math
from collections.abc import Callable
from pathlib import Path

from drivers.transport.can_port import channel_problem, interface_problem
from rcm_hil.config.bench import DEFAULT_CONFIG, BenchConfig, load_bench_config
from rcm_hil.config.errors import ConfigError
from rcm_hil.telemetry import keys


def add_config_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "-c",
        "--config",
        type=Path,
        default=DEFAULT_CONFIG,
        help="bench configuration (default: configs/bench.yaml)",
    )
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY.PATH=VALUE",
        help="override one configuration value (YAML syntax), e.g. clock.period=0.002",
    )


def component_override(key: str, name: str, config_path: Path, folder: str) -> str:
    """`key={include: <folder>/<name>.yaml}` when that file exists beside the configuration,
    else `key={type: <name>}` (the type's defaults)."""
    if (config_path.parent / folder / f"{name}.yaml").is_file():
        return f"{key}={{include: {folder}/{name}.yaml}}"
    return f"{key}={{type: {name}}}"


def load_config(args: argparse.Namespace, extra: list[str] | None = None) -> BenchConfig:
    """The configuration the arguments name, overrides applied in order (extra ones first)."""
    return load_bench_config(args.config, tuple([*(extra or []), *args.overrides]))


def number(
    kind: type[int] | type[float] = float, what: str | None = None, *, above_zero: bool = False
) -> Callable[[str], int | float]:
    """An argparse type: a finite number of ``kind``, 0 or more (above 0 with ``above_zero``);
    one outside gets "must be ``what``" (default: the range said plainly). argparse names the
    option."""
    if what is None:
        what = "a finite number above 0" if above_zero else "a finite number ≥ 0"

    def parse(text: str) -> int | float:
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{text!r} is not {'an integer' if kind is int else 'a number'}"
            ) from None
        if not (math.isfinite(value) and (value > 0 if above_zero else value >= 0)):
            raise argparse.ArgumentTypeError(f"{text!r} must be {what}")
        return value

    parse.__name__ = kind.__name__  # argparse's "invalid <name> value" messages
    return parse


def check_bus(
    interface: str, channel: str | None, options: tuple[str, str] = ("--bus", "--channel")
) -> None:
    """:raises ConfigError: an ``interface`` python-can does not have, no ``channel``, or one
    that interface cannot take, naming the option (``options``: the interface's, the
    channel's) that gave it."""
    interface_option, channel_option = options
    if (problem := interface_problem(interface)) is not None:
        raise ConfigError(interface_option, "", problem)
    if channel is None:
        raise ConfigError(interface_option, "", f"needs {channel_option}")
    if (problem := channel_problem(interface, channel)) is not None:
        raise ConfigError(channel_option, "", problem)


def check_run_id(run_id: str) -> str:
    """:raises ConfigError: a run id that cannot be a chunk of the run's Zenoh keys."""
    try:
        return keys.check_chunk(run_id, "run id")
    except ValueError as exc:
        raise ConfigError("--run-id", "", str(exc)) from None
