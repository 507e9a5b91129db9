"""`rcm-hil campaign FILE [--jobs N] [--in-process] [--cluster ADDRESS] [--out DIR]`: every
controller of a campaign file under every condition, lockstep runs in parallel worker
processes (or on a Dask cluster), a progress bar over the runs, one comparison table at the
end (also in DIR/report.txt; every metric in DIR/results.json and, as `rcm-hil compare` puts
them side by side, in DIR/comparison.txt; one MCAP per run in DIR)."""

import argparse
import os
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

from rcm_hil.cli.common import number
from rcm_hil.config.errors import ConfigError

DEFAULT_OUT = Path("logs")


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("campaign", help="a campaign of lockstep runs and their comparison")
    parser.add_argument(
        "file", type=Path, metavar="FILE", help="campaign file, e.g. configs/campaigns/paper.yaml"
    )
    parser.add_argument(
        "--jobs",
        type=number(int, above_zero=True),
        default=os.cpu_count() or 1,
        metavar="N",
        help="runs at the same time, each in its own worker process (default: "
        "the machine's CPU count)",
    )
    parser.add_argument(
        "--in-process",
        action="store_true",
        help="each run in its worker process: the same control loop, master, "
        "drive firmware and plant without processes, Zenoh or bus",
    )
    parser.add_argument(
        "--cluster",
        metavar="ADDRESS",
        help="send the runs to the Dask distributed scheduler at ADDRESS "
        "(e.g. tcp://127.0.0.1:8786; needs the 'cluster' extra)",
    )
    parser.add_argument(
        "--out",
        type=Path,
        metavar="DIR",
        help="folder of the runs' MCAP files and the report (default: logs/campaign-<UTC stamp>)",
    )
    parser.add_argument(
        "--duration",
        type=number(float, above_zero=True),
        metavar="S",
        help="bench time of every run, s (default: the file's)",
    )
    parser.set_defaults(handler=main)


def _out_dir(args: argparse.Namespace) -> Path:
    out = args.out or DEFAULT_OUT / f"campaign-{datetime.now(UTC):%Y%m%dT%H%M%SZ}"
    if out.exists() and not out.is_dir():
        raise ConfigError("--out", "", f"{out} is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError("--out", "", f"{out}: cannot create it: {exc.strerror}") from None
    return out


def main(args: argparse.Namespace) -> int:
    # imported here: the analysis (numpy, the analysis package) only for this command
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    from rcm_hil.campaign.cluster import address_problem, run_cluster
    from rcm_hil.campaign.local import Interrupted, run_local
    from rcm_hil.campaign.report import campaign_table, comparison_report, results_json
    from rcm_hil.campaign.spec import load_campaign, plan_runs
    from rcm_hil.hardware.in_process import check_in_process
    from rcm_hil.supervisor.run import checked_trajectory

    if not args.file.is_file():
        raise ConfigError(str(args.file), "", "no such campaign file")
    if args.cluster is not None:
        if (problem := address_problem(args.cluster)) is not None:
            raise ConfigError("--cluster", "", problem)
        try:
            import distributed  # noqa: F401 - only to tell the user what is missing
        except ImportError:
            raise ConfigError(
                "--cluster",
                "",
                "needs the Dask distributed package: pip install 'rcm-hil[cluster]'",
            ) from None
    runs = plan_runs(load_campaign(args.file), args.file, args.duration)
    for run in runs:  # bad input here, once, not in each worker after others have started
        checked_trajectory(run.config)
        if args.in_process:
            check_in_process(run.config)
    out = _out_dir(args)
    where = (
        f"the Dask cluster at {args.cluster}"
        if args.cluster
        else f"{args.jobs} local worker process(es)"
    )
    mode = "in process" if args.in_process else "over the full bench"
    print(
        f"campaign {args.file}: {len(runs)} lockstep runs of "
        f"{runs[0].config.duration:g} s {mode} on {where}; recording to {out}/",
        flush=True,
    )
    start = time.monotonic()
    interrupted = False
    with Progress(
        "[progress.description]{task.description}",
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        transient=True,
        disable=not sys.stderr.isatty(),
    ) as progress:
        task = progress.add_task("runs", total=len(runs))

        def done(result) -> None:
            progress.update(
                task, advance=1, description=f"{result.condition} / {result.controller}"
            )

        if args.cluster is not None:
            try:
                results = run_cluster(runs, str(out.resolve()), args.in_process, args.cluster, done)
            except ConnectionError as exc:
                raise ConfigError("--cluster", "", str(exc)) from None
            except Interrupted as stopped:
                results, interrupted = stopped.results, True
        else:
            try:
                results = run_local(runs, str(out), args.in_process, args.jobs, done)
            except Interrupted as stopped:
                results, interrupted = stopped.results, True
    wall = time.monotonic() - start
    table = campaign_table(results)
    (out / "report.txt").write_text(table + "\n")
    (out / "results.json").write_text(results_json(results) + "\n")
    if (comparison := comparison_report(results)) is not None:
        (out / "comparison.txt").write_text(comparison + "\n")
    failed = [r for r in results if r.failure is not None]
    print(table)
    if interrupted:
        print(f"\nSTOPPED by Ctrl-C: {len(results)} of {len(runs)} runs done")
    print(
        f"\n{len(results) - len(failed)} of {len(results)} runs completed in {wall:.1f} s "
        f"wall time; report: {out / 'report.txt'}, every metric: {out / 'results.json'} "
        f"and side by side: {out / 'comparison.txt'}"
    )
    return 1 if failed or interrupted else 0
