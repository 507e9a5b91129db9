"""Helpers for tests that run the whole bench as a user does: `rcm-hil run` in a subprocess."""

import gzip
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import orjson

from rcm_hil.recording.reader import read_run

TIMING_FIELDS = ("period", "latency", "compute", "late")
# /controller/state fields recorded since the golden capture below: left out of comparisons
# with it (the fields it has must still be equal).
LATER_FIELDS = ("tau_actual", "approach")
# /controller/state of `rcm-hil run --bus virtual --clock lockstep --duration 5 --controller
# fsmcc` without its timing fields, captured from main at ccf8bb1 and again with the drives'
# holding brakes: closed until enable, they hold joint 7, which used to sink one
# encoder count under gravity in the three enable cycles. With `brake: null` on every emulated
# drive a run still gives the values of ccf8bb1 exactly.
GOLDEN = Path(__file__).with_name("data") / "lockstep_fsmcc_5s_controller_state.json.gz"


def golden_values() -> list[dict]:
    return orjson.loads(gzip.decompress(GOLDEN.read_bytes()))


def state_values(path: Path) -> list[dict]:
    """The /controller/state messages of a recording without their timing fields, and without
    the approach flag (newer than GOLDEN) once checked False: a run from the plant's initial
    state starts at the trajectory's first point, with no approach."""
    states = read_run(path).channels["/controller/state"]
    assert not any(m.get("approach") for m in states), "an approach ran"
    return [{k: v for k, v in m.items() if k not in TIMING_FIELDS + LATER_FIELDS} for m in states]


def rcm_hil(*args: str, timeout: float = 120.0) -> subprocess.CompletedProcess:
    """Run `rcm-hil ARGS` to completion."""
    return subprocess.run(
        [sys.executable, "-m", "rcm_hil.cli.main", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        stdin=subprocess.DEVNULL,
    )


def start_rcm_hil(*args: str) -> subprocess.Popen:
    """Start `rcm-hil ARGS` without waiting."""
    return subprocess.Popen(
        [sys.executable, "-m", "rcm_hil.cli.main", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        stdin=subprocess.DEVNULL,
    )


def children_of(pid: int) -> dict[str, int]:
    """{'emulator': pid, 'recorder': pid} of a running `rcm-hil run`, from /proc."""
    found = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            cmdline = (entry / "cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        if ppid != pid:
            continue
        for role, command in (("emulator", b"emulate"), ("recorder", b"record")):
            if command in cmdline:
                found[role] = int(entry.name)
    return found


def both_children(pid: int) -> dict[str, int] | None:
    """The emulator's and recorder's pids once both are running, else None."""
    children = children_of(pid)
    return children if len(children) == 2 else None


def wait_for(predicate, timeout: float, what: str):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def wait_until_cycling(log_path: Path, process: subprocess.Popen, timeout: float = 30.0) -> None:
    """Until the control loop runs: the MCAP (flushed every 0.25 s) holds controller state."""
    from rcm_hil.recording.reader import read_run

    def cycling() -> bool:
        assert process.poll() is None, process.communicate()
        if not log_path.exists() or log_path.stat().st_size < 2000:
            return False
        try:
            return len(read_run(log_path).channels.get("/controller/state", [])) > 200
        except Exception:
            return False

    wait_for(cycling, timeout, f"controller state in {log_path}")


def kill(pid: int) -> None:
    os.kill(pid, signal.SIGKILL)


def gone(pid: int, timeout: float = 5.0) -> bool:
    """Whether process `pid` has ended within `timeout` s (orphans would live on under init)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.05)
    return False


@dataclass(frozen=True)
class Interrupted:
    """How a run that was interfered with ended."""

    returncode: int
    stdout: str
    stderr: str
    children: dict[str, int]  # pids of emulator and recorder while it ran


def interfere_with_run(
    out: Path, duration: float, act: Callable[[subprocess.Popen, dict[str, int]], None]
) -> Interrupted:
    """Start a lockstep `rcm-hil run` writing `out`, wait until it cycles and both children
    run, call `act(run, children)`, then wait for the run to end (it is killed if anything
    fails on the way)."""
    run = start_rcm_hil(
        "run",
        "--bus",
        "virtual",
        "--clock",
        "lockstep",
        "--duration",
        str(duration),
        "--out",
        str(out),
    )
    try:
        wait_until_cycling(out, run)
        children = wait_for(lambda: both_children(run.pid), 10, "both child pids")
        act(run, children)
        stdout, stderr = run.communicate(timeout=90)
    finally:
        run.kill()
        run.wait()
    return Interrupted(run.returncode, stdout, stderr, children)
