"""`rcm-hil analyze LOG [--json] [--report DIR] [--skip S]`: a recorded run's metrics, and
its figures and report page."""

import argparse
import sys
from pathlib import Path

from rcm_hil.cli.common import number

REPORT_PAGE = "report.html"


def add_report_arguments(parser: argparse.ArgumentParser) -> None:
    """``--report DIR`` and ``--skip S``, which analyze and compare share."""
    parser.add_argument(
        "--report",
        type=Path,
        metavar="DIR",
        help="write the PNG figures and a self-contained HTML page into DIR",
    )
    parser.add_argument(
        "--skip",
        type=number(what="a finite number of seconds, >= 0"),
        default=0.0,
        metavar="S",
        help="leave the cycles before bench time S (s) out of the tracking, "
        "tip and friction metrics (the start-up transient); timing, CAN "
        "and events count the whole run",
    )


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("analyze", help="metrics, figures and a report of a recorded run")
    parser.add_argument("log", type=Path, help="MCAP recording of a bench run")
    parser.add_argument("--json", action="store_true", help="print the metrics as JSON")
    add_report_arguments(parser)
    parser.set_defaults(handler=main)


def main(args: argparse.Namespace) -> int:
    # Imported here, not above: every `rcm-hil` start (the bench's three processes too) would
    # pay for numpy and the analysis, about 0.2 s.
    import orjson

    from rcm_hil.analysis.html_report import run_page
    from rcm_hil.analysis.report_files import check_report_dir, write_report
    from rcm_hil.analysis.run_analysis import analyze_run
    from rcm_hil.analysis.text_report import analysis_text
    from rcm_hil.recording.loader import load_run

    if args.report is not None:
        check_report_dir(args.report)
    analysis = analyze_run(load_run(args.log), args.skip)
    if args.json:
        # orjson writes NaN as null: the output stays JSON
        sys.stdout.write(
            orjson.dumps(analysis.to_json(), option=orjson.OPT_INDENT_2).decode() + "\n"
        )
    else:
        print(analysis_text(analysis))
    if args.report is not None:
        from rcm_hil.analysis.figures import run_figures  # matplotlib only for figures

        figures = run_figures(analysis)
        page = write_report(args.report, REPORT_PAGE, run_page(analysis, figures), figures)
        print(f"report: {page}", file=sys.stderr if args.json else sys.stdout)
    if not analysis.info.complete:
        print(
            f"rcm-hil analyze: {args.log}: recovered prefix, the run is not all there",
            file=sys.stderr,
        )
    return 0
