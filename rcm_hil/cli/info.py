"""`rcm-hil info FILE`: what an MCAP recording of the bench holds."""

import argparse
from pathlib import Path

from rcm_hil.recording.errors import RecordingError
from rcm_hil.recording.reader import read_run
from rcm_hil.recording.topics import LOST_METADATA


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("info", help="summarise an MCAP recording")
    parser.add_argument("file", type=Path, help="MCAP file")
    parser.set_defaults(handler=main)


def main(args: argparse.Namespace) -> int:
    log = read_run(args.file)
    if log.loss is not None and not (log.channels or log.undecoded or log.metadata):
        # an MCAP start and nothing readable after it: no prefix to show
        raise RecordingError(log.path, f"nothing recoverable: {log.loss.damage[0].reason}")
    print(f"{log.path}: {'complete' if log.complete else 'recovered prefix'}")
    if log.loss is not None:
        print(f"  loss: {log.loss.describe()}")
    lost = log.metadata.get(LOST_METADATA)
    if lost is not None:
        print(f"  {lost.get('message', 'the run ended without its end-of-run record')}")
    for topic, messages in sorted(log.channels.items()):
        print(f"  {topic:<28} {len(messages):>8} messages")
    for topic, count in sorted(log.undecoded.items()):
        print(f"  {topic:<28} {count:>8} messages (no decoder)")
    run = log.metadata.get("run", {})
    for key in ("run_id", "clock", "host", "pids"):
        if key in run:
            print(f"  {key}: {run[key]}")
    return 0
