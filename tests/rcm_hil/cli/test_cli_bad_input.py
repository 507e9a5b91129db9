"""Every option of every subcommand, given a bad value, and every bad input a user was seen to
try: exit status 2, one line on stderr that names the value, no traceback, nothing started.
Each case runs in a process of its own, forked from a server that has imported the command
line once (multiprocessing's forkserver): the command's own code from `main(argv)` on, as the
`rcm-hil` script runs it, without paying an interpreter's start-up and imports 141 times.

The corpus is checked against the parsers themselves: an option added without a bad value
here fails :func:`test_every_option_of_every_subcommand_has_a_bad_value`.
"""

import argparse
import multiprocessing
import os
import re
import sys
import traceback
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import pytest

from rcm_hil.cli.main import build_parser

pytestmark = pytest.mark.timeout(120)

NOBODY = "unixsock-stream//tmp/rcm-hil-no-such-dir/nobody.sock"  # nothing listens there
# What a command needs besides the option under test, so that only that option is wrong.
BASE = {
    "run": ["--out", "{tmp}/never.mcap"],
    "emulate": [],
    "record": ["--endpoint", NOBODY, "--run-id", "r1", "--out", "{tmp}/never.mcap"],
    "replay": [],
    "info": [],
    "analyze": [],
    "compare": [],
    "validate": [],
    # never the runtime directory's runs: a case that went through would stop them
    "stop": ["--endpoint", NOBODY],
    "drives": [],
    "campaign": [],
}
REPLAY_ZENOH = ["{tmp}/none.mcap", "--endpoint", NOBODY]
REPLAY_BUS = ["{tmp}/none.mcap", "--to-bus", "rcm_virtual", "--channel", "c"]
PAPER = str(Path(__file__).resolve().parents[3] / "configs" / "campaigns" / "paper.yaml")
# (command, option) → cases of (arguments, the text the error line must contain). A flag's bad
# value is an explicit argument it does not take; a positional argument's option is its name.
CORPUS: dict[tuple[str, str], list[tuple[list[str], str]]] = {
    ("run", "--config"): [(["--config", "/no/such/bench.yaml"], "/no/such/bench.yaml")],
    ("run", "--set"): [
        (["--set", "nosuch.key=1"], "nosuch"),
        (["--set", "duration"], "duration"),
        (["--set", "trajectory={type: csv, params: {path: {tmp}/none.csv}}"], "none.csv"),
        # the approach cannot end at the sinusoid's 0.47 rad/s
        (["--set", "approach.max_speed=[0.3,0.8,0.03]"], "approach: joint 5"),
        (["--set", "approach.max_speed=[2,0.8,0.03]"], "approach.max_speed[0]"),
    ],
    ("run", "--bus"): [
        (["--bus", "nosuch"], "nosuch"),
        (["--bus", "socketcan", "--channel", "vcan0"], "socketcan"),
    ],
    ("run", "--channel"): [(["--channel", "bad/chan"], "bad/chan")],
    ("run", "--emulate"): [(["--emulate=yes"], "yes")],
    ("run", "--clock"): [(["--clock", "sometimes"], "sometimes")],
    ("run", "--duration"): [
        (["--duration", "-1"], "-1"),
        (["--duration", "0"], "0.0"),
        (["--duration", "1e-9"], "1e-09"),
        (["--duration", "nan"], "nan"),
        (["--duration", "abc"], "abc"),
    ],
    ("run", "--controller"): [(["--controller", "nosuch"], "nosuch")],
    ("run", "--trajectory"): [
        (["--trajectory", "nosuch"], "nosuch"),
        (["--trajectory", "csv", "--set", "trajectory.params.path={tmp}/columns.csv"], "q7"),
    ],
    ("run", "--faults"): [(["--faults", "nosuch"], "nosuch")],
    ("run", "--inject"): [
        (["--inject", "nonsense"], "nonsense"),
        (["--inject", "drop:probability=2"], "2"),
        (["--inject", "drop:from=nowhere"], "nowhere"),
        (["--inject", "drop;seed=x"], "x"),
        (["--inject", ";"], ";"),
        (["--bus", "pcan", "--inject", "drop"], "pcan"),
        (["--inject", "silent:node=9"], "node 9"),
        (["--inject", "encoder_spike:node=5"], "counts"),
        (["--inject", "stall:process=recorder,duration=1"], "recorder"),
    ],
    ("run", "--allow-hardware"): [
        (["--allow-hardware=yes"], "yes"),
        (["--bus", "pcan", "--channel", "PCAN_USBBUS1"], "--allow-hardware"),
    ],
    ("run", "--out"): [
        (["--out", "{tmp}"], "{tmp}"),
        (["--out", "/proc/rcm-hil/x.mcap"], "/proc/rcm-hil/x.mcap"),
    ],
    ("emulate", "--config"): [(["--config", "/no/such/bench.yaml"], "/no/such/bench.yaml")],
    ("emulate", "--set"): [(["--set", "emulator.nosuch=1"], "nosuch")],
    ("emulate", "--bus"): [
        (["--bus", "nosuch"], "nosuch"),
        (["--bus", "socketcan", "--channel", "vcan0"], "socketcan"),
    ],
    ("emulate", "--export-eds"): [(["--export-eds", "/proc/rcm-hil/eds"], "/proc/rcm-hil")],
    ("emulate", "--channel"): [(["--channel", "bad/chan"], "bad/chan")],
    ("emulate", "--clock"): [(["--clock", "sometimes"], "sometimes")],
    ("emulate", "--endpoint"): [
        (["--endpoint", "tcp/192.0.2.1:7447"], "192.0.2.1"),
        (["--endpoint", "garbage"], "garbage"),
        (["--run-id", "r1", "--endpoint", NOBODY], NOBODY),
    ],
    ("emulate", "--run-id"): [
        (["--run-id", "a/b", "--endpoint", NOBODY], "a/b"),
        (["--run-id", "r1"], "--endpoint"),
    ],
    ("record", "--endpoint"): [
        (["--endpoint", NOBODY], NOBODY),
        (["--endpoint", "tcp/192.0.2.1:7447"], "192.0.2.1"),
    ],
    ("record", "--run-id"): [(["--run-id", "a*b"], "a*b")],
    ("record", "--out"): [
        (["--out", "{tmp}"], "{tmp}"),
        (["--out", "/proc/rcm-hil/x.mcap"], "/proc/rcm-hil/x.mcap"),
    ],
    ("record", "--listen"): [(["--listen=yes"], "yes")],
    ("record", "--can-interface"): [
        (["--can-interface", "nosuch", "--can-channel", "c"], "nosuch"),
        (["--can-interface", "rcm_virtual"], "--can-channel"),
    ],
    ("record", "--can-channel"): [
        (["--can-interface", "rcm_virtual", "--can-channel", "a/b"], "a/b"),
        (["--can-channel", "bench"], "--can-interface"),
    ],
    ("record", "--flush-interval"): [
        (["--flush-interval", "100"], "100"),
        (["--flush-interval", "abc"], "abc"),
    ],
    ("record", "--start-ns"): [(["--start-ns", "-5"], "-5"), (["--start-ns", "1.5"], "1.5")],
    ("record", "--period"): [(["--period", "nan"], "nan"), (["--period", "0.001"], "--start-ns")],
    ("replay", "log"): [
        (["{tmp}/none.mcap", "--endpoint", NOBODY], "none.mcap"),
        (["{tmp}", "--endpoint", NOBODY], "{tmp}"),
        (["{tmp}/columns.csv", "--endpoint", NOBODY], "columns.csv"),
    ],
    ("replay", "--rate"): [
        ([*REPLAY_ZENOH, "--rate", "-1"], "-1"),
        ([*REPLAY_ZENOH, "--rate", "nan"], "nan"),
        ([*REPLAY_ZENOH, "--rate", "inf"], "inf"),
        ([*REPLAY_ZENOH, "--rate", "abc"], "abc"),
    ],
    ("replay", "--loop"): [
        ([*REPLAY_ZENOH, "--loop=yes"], "yes"),
        ([*REPLAY_BUS, "--loop"], "--loop"),
    ],
    ("replay", "--topics"): [([*REPLAY_ZENOH, "--topics", "nosuch"], "nosuch")],
    ("replay", "--start"): [
        ([*REPLAY_ZENOH, "--start", "-1"], "-1"),
        ([*REPLAY_ZENOH, "--start", "2", "--end", "1"], "--end"),
    ],
    ("replay", "--end"): [([*REPLAY_ZENOH, "--end", "abc"], "abc")],
    ("replay", "--endpoint"): [
        (["{tmp}/none.mcap", "--endpoint", "tcp/192.0.2.1:7447"], "192.0.2.1"),
        (["{tmp}/none.mcap"], "--endpoint"),
    ],
    ("replay", "--listen"): [([*REPLAY_ZENOH, "--listen=yes"], "yes")],
    ("replay", "--run-id"): [([*REPLAY_ZENOH, "--run-id", "a/b"], "a/b")],
    ("replay", "--wait"): [([*REPLAY_ZENOH, "--wait", "-1"], "-1")],
    ("replay", "--to-bus"): [
        (["{tmp}/none.mcap", "--to-bus", "nosuch", "--channel", "c"], "nosuch"),
        (["{tmp}/none.mcap", "--to-bus", "virtual", "--channel", "c"], "--allow-hardware"),
        (["{tmp}/none.mcap", "--to-bus", "rcm_virtual"], "--channel"),
    ],
    ("replay", "--channel"): [
        (["{tmp}/none.mcap", "--to-bus", "rcm_virtual", "--channel", "a/b"], "a/b"),
        ([*REPLAY_ZENOH, "--channel", "c"], "--to-bus"),
    ],
    ("replay", "--allow-hardware"): [
        ([*REPLAY_BUS, "--allow-hardware=yes"], "yes"),
        ([*REPLAY_ZENOH, "--allow-hardware"], "--to-bus"),
    ],
    ("replay", "--max-torque-permille"): [
        ([*REPLAY_BUS, "--max-torque-permille", "2000"], "2000"),
        ([*REPLAY_BUS, "--max-torque-permille", "-5"], "-5"),
        ([*REPLAY_BUS, "--max-torque-permille", "1.5"], "1.5"),
    ],
    ("info", "file"): [
        (["{tmp}/none.mcap"], "none.mcap"),
        (["{tmp}"], "{tmp}"),
        (["{tmp}/columns.csv"], "columns.csv"),
    ],
    ("analyze", "log"): [
        (["{tmp}/none.mcap"], "none.mcap"),
        (["{tmp}"], "{tmp}"),
        (["{tmp}/columns.csv"], "columns.csv"),
    ],
    ("analyze", "--json"): [(["--json=yes", "{tmp}/none.mcap"], "yes")],
    ("analyze", "--report"): [
        (["{tmp}/none.mcap", "--report", "{tmp}/columns.csv"], "columns.csv")
    ],
    ("analyze", "--skip"): [
        (["{tmp}/none.mcap", "--skip", "-1"], "-1"),
        (["{tmp}/none.mcap", "--skip", "nan"], "nan"),
        (["{tmp}/none.mcap", "--skip", "abc"], "abc"),
    ],
    ("compare", "logs"): [
        (["{tmp}/columns.csv", "{tmp}/none.mcap"], "columns.csv"),
        (["{tmp}/none.mcap"], "two runs"),
    ],
    ("compare", "--baseline"): [
        (["--baseline", "{tmp}/columns.csv", "{tmp}/none.mcap"], "columns.csv")
    ],
    ("compare", "--max-ratio"): [
        (["--max-ratio", "rms_error", "{tmp}/a.mcap", "{tmp}/b.mcap"], "rms_error"),
        (["--max-ratio", "rms_error=0", "{tmp}/a.mcap", "{tmp}/b.mcap"], "rms_error=0"),
    ],
    ("compare", "--report"): [
        (["{tmp}/a.mcap", "{tmp}/b.mcap", "--report", "{tmp}/columns.csv"], "columns.csv")
    ],
    ("compare", "--skip"): [(["{tmp}/a.mcap", "{tmp}/b.mcap", "--skip", "-1"], "-1")],
    ("stop", "--run-id"): [(["--run-id", "a/b"], "a/b")],
    ("stop", "--endpoint"): [
        (["--endpoint", "tcp/192.0.2.1:7447"], "192.0.2.1"),
        (["--endpoint", NOBODY], "no live run found"),
    ],
    ("stop", "--wait"): [(["--wait", "0"], "0"), (["--wait", "abc"], "abc")],
    ("drives", "drives_command"): [
        (["nosuch"], "nosuch"),
        (["scan", "--bus", "nosuch"], "nosuch"),
        (["status", "--channel", "bad/chan"], "bad/chan"),
        (["status", "0"], "0"),
        (["sdo-read", "5", "0xZZ"], "0xZZ"),
        (["sdo-read", "5", "0x6041", "--type", "u64"], "u64"),
        (["sdo-read", "5", "0x6041", "--profile", "{tmp}/none.yaml"], "none.yaml"),
        (["sdo-write", "5", "0x6040", "abc"], "abc"),
        (["sdo-write", "5", "0x2000", "1"], "--type"),
        (
            ["sdo-write", "5", "0x6040", "6", "--bus", "pcan", "--channel", "PCAN_USBBUS1"],
            "--allow-hardware",
        ),
        (["fault-reset", "5", "--bus", "pcan", "--channel", "PCAN_USBBUS1"], "--allow-hardware"),
        (["nmt", "start", "5", "--bus", "pcan", "--channel", "PCAN_USBBUS1"], "--allow-hardware"),
        (["nmt", "reboot", "5"], "reboot"),
        (["check-profile", "{tmp}/none.yaml", "{tmp}/none.eds"], "none.yaml"),
        (["check-profile", "cia402", "{tmp}/columns.csv"], "columns.csv"),
    ],
    ("campaign", "file"): [
        (["{tmp}/none.yaml"], "none.yaml"),
        (["{tmp}/columns.csv"], "columns.csv"),
    ],
    ("campaign", "--jobs"): [([PAPER, "--jobs", "0"], "0"), ([PAPER, "--jobs", "x"], "x")],
    ("campaign", "--in-process"): [([PAPER, "--in-process=yes"], "yes")],
    ("campaign", "--cluster"): [
        ([PAPER, "--cluster", "garbage"], "garbage"),
        ([PAPER, "--cluster", "tcp://127.0.0.1"], "127.0.0.1"),
    ],
    ("campaign", "--out"): [
        ([PAPER, "--out", "{tmp}/columns.csv"], "columns.csv"),
        ([PAPER, "--out", "/proc/rcm-hil/x"], "/proc/rcm-hil/x"),
    ],
    ("campaign", "--duration"): [
        ([PAPER, "--duration", "0"], "0"),
        ([PAPER, "--duration", "nan"], "nan"),
    ],
    ("validate", "--config"): [(["--config", "{tmp}/columns.csv"], "columns.csv")],
    ("validate", "--set"): [
        (["--set", "clock.period=-0.001"], "-0.001"),
        (["--set", "trajectory={type: csv, params: {path: {tmp}}}"], "{tmp}"),
    ],
}


def options_of_every_subcommand() -> set[tuple[str, str]]:
    parser = build_parser()
    [commands] = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return {
        (name, action.option_strings[-1] if action.option_strings else action.dest)
        for name, sub in commands.choices.items()
        for action in sub._actions
        if not isinstance(action, argparse._HelpAction)
    }


def test_every_option_of_every_subcommand_has_a_bad_value():
    options = options_of_every_subcommand()
    assert options - set(CORPUS) == set(), "options without a bad value in the corpus"
    assert set(CORPUS) - options == set(), "corpus entries for options that do not exist"


CASES = {
    f"{command} {' '.join(args)}": (command, args, expected)
    for (command, _), cases in CORPUS.items()
    for args, expected in cases
}


@dataclass(frozen=True)
class Result:
    returncode: int | None
    stdout: str
    stderr: str


def _command_line(argv: list[str], out: str, err: str, status: str) -> None:
    """In the forked process: `rcm-hil argv` with stdout and stderr into files, its exit
    status the process's, also written to `status` (the forkserver's own report of it is
    lost now and then on a busy machine: 255); what escapes `main` is printed as the
    interpreter would."""
    from rcm_hil.cli.main import main

    for fd, path in ((1, out), (2, err)):
        os.dup2(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC), fd)
    try:
        code = main(argv)
    except SystemExit as stop:
        code = stop.code if isinstance(stop.code, int) else 1
    except BaseException:
        traceback.print_exc()
        code = 1
    sys.stdout.flush()
    sys.stderr.flush()
    Path(status).write_text(str(code))
    os._exit(code)


def run_case(forks, directory: Path, command: str, args: list[str]) -> Result:
    directory.mkdir()
    (directory / "columns.csv").write_text("t,q5,q6\n0,0,0\n1,0,0\n")
    fill = [arg.replace("{tmp}", str(directory)) for arg in [*BASE[command], *args]]
    out, err, status = (
        directory.parent / f"{directory.name}.{name}" for name in ("out", "err", "status")
    )
    process = forks.Process(
        target=_command_line, args=([command, *fill], str(out), str(err), str(status))
    )
    process.start()
    process.join(60)  # a hang check
    if process.exitcode is None:
        process.kill()
        process.join()
    return Result(
        int(status.read_text()) if status.exists() else process.exitcode,
        out.read_text() if out.exists() else "",
        err.read_text() if err.exists() else "",
    )


@pytest.fixture(scope="module")
def results(tmp_path_factory) -> dict[str, tuple[Path, Result]]:
    """Every case run once, four at a time."""
    root = tmp_path_factory.mktemp("bad-input")
    forks = multiprocessing.get_context("forkserver")
    forks.set_forkserver_preload(["rcm_hil.cli.main"])
    with ThreadPoolExecutor(4) as pool:
        futures = {
            name: (root / str(n), pool.submit(run_case, forks, root / str(n), command, args))
            for n, (name, (command, args, _)) in enumerate(CASES.items())
        }
        return {name: (directory, future.result()) for name, (directory, future) in futures.items()}


@pytest.mark.parametrize("name", CASES)
def test_a_bad_value_gets_one_line_exit_2_and_no_traceback(name, results):
    command, _, expected = CASES[name]
    directory, result = results[name]
    assert result.returncode == 2, result.stdout + result.stderr
    assert "Traceback" not in result.stderr + result.stdout
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    # argparse names a subcommand's own subcommand too: "rcm-hil drives status: error: …"
    assert re.match(rf"rcm-hil {command}( [a-z-]+)?: error: ", lines[0]), lines[0]
    assert expected.replace("{tmp}", str(directory)) in lines[0], lines[0]
    assert [p.name for p in directory.iterdir()] == ["columns.csv"]  # refused before anything
    assert not Path("/proc/rcm-hil").exists()
