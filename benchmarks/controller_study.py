"""Controller study through the bench's own path: PID, SMC, FSMCC under the conditions of
configs/campaigns/paper.yaml, and the smoothness settings the paper leaves open (SMC's K, Δ,
sgn/sat; FSMCC's robust term), each a lockstep run of the campaign's in-process hardware
(`ControlLoop`, the master, the drive firmware and the plant in one process), so that the
study and the bench cannot drift apart.

Runs of 10 s on the default sinusoid at 1 kHz, in worker processes (--jobs, default 2);
metrics over the whole run, from each run's MCAP as `rcm-hil analyze` reads it.
Run: .venv/bin/python benchmarks/controller_study.py [--jobs N]
"""

from __future__ import annotations

import argparse
import dataclasses
import tempfile
import time
from pathlib import Path

from rcm_hil.campaign.local import run_local
from rcm_hil.campaign.runner import RunResult
from rcm_hil.campaign.spec import RunPlan, load_campaign, plan_runs
from rcm_hil.controllers.fsmcc import FsmccParams
from rcm_hil.controllers.registry import ControllerParams
from rcm_hil.controllers.smc import SmcParams

PAPER = Path(__file__).resolve().parents[1] / "configs" / "campaigns" / "paper.yaml"
DURATION = 10.0
VARIANTS: dict[str, ControllerParams] = {
    "smc K=1.5 sat Δ=0.1": SmcParams(),
    "smc K=1.5 sat Δ=0.01": SmcParams(boundary_layer=(0.01,) * 3),
    "smc K=1.5 sgn": SmcParams(switching="sgn"),
    "smc K=15 sat Δ=0.1": SmcParams(k=(15.0,) * 3),
    "smc K=15 sgn": SmcParams(k=(15.0,) * 3, switching="sgn"),
    "fsmcc W sgn": FsmccParams(),
    "fsmcc W sat Δ=0.1": FsmccParams(robust="sat"),
    "fsmcc W sat Δ=0.01": FsmccParams(robust="sat", robust_boundary_layer=(0.01,) * 3),
}
COLUMNS = (
    ("rms_error", "rms e", "9.2e"),
    ("max_error", "max e", "9.2e"),
    ("rms_velocity_error", "rms ė", "9.2e"),
    ("chattering", "TV/s", "9.1f"),
    ("hp_torque_rms", "hp rms", "8.3f"),
    ("peak_torque", "peak τ", "8.2f"),
)
HEADER = (
    f"{'scenario':<12} {'controller':<22} {'j':>1} "
    + " ".join(f"{head:>{int(fmt.split('.')[0])}}" for _, head, fmt in COLUMNS)
    + " clamped"
)


def plans() -> list[RunPlan]:
    """The paper campaign's runs (10 s), then the variants under its first condition."""
    runs = list(plan_runs(load_campaign(PAPER), PAPER, DURATION))
    nominal = runs[0]
    for label, params in VARIANTS.items():
        index = len(runs)
        runs.append(
            RunPlan(
                index,
                label,
                nominal.condition,
                nominal.seed,
                dataclasses.replace(nominal.config, controller=params),
                f"{index:02d}_variant.mcap",
            )
        )
    return runs


def print_rows(result: RunResult) -> None:
    for j, joint in enumerate(("j5", "j6", "j7")):
        cells = " ".join(f"{result.value(f'{family}.{joint}'):{fmt}}" for family, _, fmt in COLUMNS)
        clamped = f" {result.value('clamped_cycles'):7.0f}" if j == 0 else ""
        print(f"{result.condition:<12} {result.controller:<22} {5 + j:>1} {cells}{clamped}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    started = time.perf_counter()
    runs = plans()
    with tempfile.TemporaryDirectory(prefix="rcm-study-") as out:
        results = run_local(runs, out, True, args.jobs, lambda _: None)
    failed = [r for r in results if r.failure is not None]
    for r in failed:
        print(f"FAILED: {r.condition} {r.controller}: {r.failure}")
    print(
        "units: e rad (5, 6) / m (7); ė rad/s / m/s; TV/s N·m/s / N/s (chattering index: "
        "total variation of τ per second); hp rms = RMS of τ above 20 Hz; τ N·m / N; "
        "clamped: cycles whose command was clamped to safety.tau_max"
    )
    print(HEADER)
    paper = len(runs) - len(VARIANTS)
    for result in results[:paper]:
        print_rows(result)
    print()
    print("smoothness settings, nominal scenario")
    print(HEADER)
    for result in results[paper:]:
        print_rows(result)
    print(
        f"\n{len(runs)} runs of {DURATION:g} s in {time.perf_counter() - started:.0f} s "
        f"({args.jobs} worker processes)"
    )


if __name__ == "__main__":
    main()
