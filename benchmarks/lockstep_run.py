"""The command line of a lockstep bench run that a benchmark records or times (imported by the
benchmarks beside it, which run as scripts from this folder)."""

import sys
from pathlib import Path


def lockstep_run(out: Path, seconds: float, *extra: str) -> list[str]:
    """`rcm-hil run --bus virtual --clock lockstep` with this interpreter, ``seconds`` of bench
    time recorded into ``out``, the shipped configuration but for ``extra`` arguments."""
    return [
        sys.executable,
        "-m",
        "rcm_hil.cli.main",
        "run",
        "--bus",
        "virtual",
        "--clock",
        "lockstep",
        "--duration",
        f"{seconds:g}",
        "--out",
        str(out),
        *extra,
    ]
