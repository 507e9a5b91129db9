"""Arguments several subcommands share: the configuration file and its overrides."""

import argparse
import math
from collections.abc import Callable
from pathlib import Path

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


def positive(kind: type[int] | type[float]) -> Callable[[str], int | float]:
    """An argparse type: a finite number of ``kind`` above 0 (argparse names the option)."""

    def parse(text: str) -> int | float:
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{text!r} is not {'an integer' if kind is int else 'a number'}"
            ) from None
        if not (math.isfinite(value) and value > 0):
            raise argparse.ArgumentTypeError(f"{text!r} must be a finite number above 0")
        return value

    parse.__name__ = kind.__name__  # argparse's "invalid <name> value" messages
    return parse


def check_run_id(run_id: str) -> str:
    """:raises ConfigError: a run id that cannot be a chunk of the run's Zenoh keys."""
    try:
        return keys.check_chunk(run_id, "run id")
    except ValueError as exc:
        raise ConfigError("--run-id", "", str(exc)) from None
