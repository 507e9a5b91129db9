"""`rcm-hil compare LOG LOG… [--report DIR]`: recorded runs side by side, ratios to the first;
with `--baseline GOLDEN.mcap --max-ratio METRIC=R …` a regression gate (exit 1 naming each
metric that got worse)."""

import argparse
import math
from pathlib import Path

from rcm_hil.cli.analyze import add_report_arguments
from rcm_hil.config.errors import ConfigError

REPORT_PAGE = "compare.html"
EXIT_WORSE = 1


def limit(text: str) -> tuple[str, float]:
    """An argparse type: ``METRIC=R``, R a finite ratio above 0."""
    name, equals, value = text.partition("=")
    if not equals or not name:
        raise argparse.ArgumentTypeError(f"{text!r} is not METRIC=RATIO (e.g. rms_error=1.1)")
    try:
        ratio = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: {value!r} is not a number") from None
    if not (math.isfinite(ratio) and ratio > 0):
        raise argparse.ArgumentTypeError(f"{text!r}: the ratio must be a finite number above 0")
    return name, ratio


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("compare", help="recorded runs side by side; a regression gate")
    parser.add_argument(
        "logs",
        nargs="+",
        type=Path,
        metavar="LOG",
        help="MCAP recordings of bench runs; the first is the reference "
        "unless --baseline names one",
    )
    parser.add_argument(
        "--baseline",
        type=Path,
        metavar="GOLDEN.mcap",
        help="the reference run every LOG is held to",
    )
    parser.add_argument(
        "--max-ratio",
        action="append",
        type=limit,
        default=[],
        metavar="METRIC=R",
        help="exit 1 when a run's METRIC is above R times the reference's "
        "(or the run lacks it, or its recording is incomplete); METRIC is "
        "a key (rms_error.j5) or a family (rms_error: every joint); "
        "repeatable",
    )
    add_report_arguments(parser)
    parser.set_defaults(handler=main)


def _names(paths: list[Path]) -> list[str]:
    """Each run's short name: its file's stem, numbered where two are alike."""
    stems = [path.stem for path in paths]
    return [stem if stems.count(stem) == 1 else f"{i + 1}:{stem}" for i, stem in enumerate(stems)]


def main(args: argparse.Namespace) -> int:
    # imported here for the reason rcm_hil.cli.analyze.main gives
    from rcm_hil.analysis.comparison import compare, gated_keys, regressions
    from rcm_hil.analysis.html_report import compare_page
    from rcm_hil.analysis.report_files import check_report_dir, write_report
    from rcm_hil.analysis.run_analysis import analyze_run
    from rcm_hil.analysis.text_report import comparison_text
    from rcm_hil.recording.loader import load_run

    paths = [*([args.baseline] if args.baseline is not None else []), *args.logs]
    if len(paths) < 2:
        raise ConfigError(
            "LOG", "", "compare needs two runs or more (LOG LOG…, or --baseline GOLDEN.mcap LOG)"
        )
    if args.report is not None:
        check_report_dir(args.report)
    comparison = compare([analyze_run(load_run(path), args.skip) for path in paths])
    limits = dict(args.max_ratio)
    unknown = [name for name in limits if not gated_keys(comparison, name)]
    if unknown:
        families = ", ".join(dict.fromkeys(m.family for m in comparison.metrics))
        raise ConfigError(
            "--max-ratio",
            "",
            f"no metric {', '.join(map(repr, unknown))} in these runs (metrics: {families})",
        )
    names = _names(paths)
    print(comparison_text(comparison, names))
    if args.report is not None:
        from rcm_hil.analysis.overlay import overlay_figures  # matplotlib, for figures only

        figures = overlay_figures(comparison.runs, names)
        page = write_report(
            args.report, REPORT_PAGE, compare_page(comparison, names, figures), figures
        )
        print(f"report: {page}")
    if not limits:
        return 0
    failures = [r.describe() for r in regressions(comparison, limits)]
    failures += [
        f"{run.info.path}: recording incomplete, the gate cannot vouch for it"
        for run in comparison.runs
        if not run.info.complete
    ]
    for failure in failures:
        print(f"WORSE: {failure}")
    print(
        f"gate: {len(failures)} failure(s) against {paths[0]}"
        if failures
        else f"gate: every limited metric within its limit against {paths[0]}"
    )
    return EXIT_WORSE if failures else 0
