"""`rcm-hil`: one thin module per subcommand; errors map to exit codes (docs/architecture.md §10).

0 ok, 1 run failed or safety stop, 2 bad input (a message naming the file, key or frame and the
reason, no traceback).
"""

import argparse
import os
import sys
from collections.abc import Sequence
from typing import NoReturn

from rcm_hil.cli import (
    analyze,
    campaign,
    compare,
    drives,
    emulate,
    info,
    record,
    replay,
    run,
    stop,
    validate,
)
from rcm_hil.errors import BadInputError

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2
_COMMANDS = (run, emulate, record, replay, info, analyze, compare, validate, campaign, drives, stop)


class _Parser(argparse.ArgumentParser):
    """Bad arguments get one line, the usage being one ``--help`` away. The subcommands'
    parsers are of this class too (argparse makes them of their parent's)."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="rcm-hil", description="Hardware-in-the-loop bench for the RCM of a surgical robot."
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in _COMMANDS:
        command.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        status = args.handler(args)
        sys.stdout.flush()
        return status
    except BadInputError as exc:
        print(f"rcm-hil {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:
        # The reader went away (`rcm-hil info run.mcap | head -1`): nothing to say to anyone;
        # stdout goes to /dev/null so that the interpreter's final flush stays quiet too.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
