"""Arguments several subcommands share: the configuration file and its overrides."""

import argparse
from pathlib import Path

from rcm_hil.config.bench import DEFAULT_CONFIG, BenchConfig, load_bench_config


def add_config_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "-c", "--config", type=Path, default=DEFAULT_CONFIG,
        help="bench configuration (default: configs/bench.yaml)",
    )
    parser.add_argument(
        "--set", dest="overrides", action="append", default=[], metavar="KEY.PATH=VALUE",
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
