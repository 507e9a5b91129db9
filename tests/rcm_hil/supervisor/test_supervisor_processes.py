"""Child processes: exit descriptions, logs, stopping, CPU time, and dying with the parent."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rcm_hil.supervisor.processes import AccountedPopen, Child, describe_exit, spawn_rcm_hil

pytestmark = pytest.mark.timeout(30)


@pytest.mark.parametrize(
    ("returncode", "text"),
    [
        (None, "running"),
        (0, "exited with status 0"),
        (3, "exited with status 3"),
        (-signal.SIGKILL, "killed by SIGKILL"),
        (-signal.SIGTERM, "killed by SIGTERM"),
        (-200, "killed by signal 200"),
    ],
)
def test_describe_exit(returncode, text):
    assert describe_exit(returncode) == text


def test_spawned_subcommand_output_lands_in_its_log(tmp_path):
    log = tmp_path / "logs" / "validate.log"  # the folder does not exist yet
    child = spawn_rcm_hil("validator", ["validate"], log)
    assert child.role == "validator" and child.pid == child.process.pid
    assert child.process.wait(timeout=20) == 0
    assert not child.alive()
    assert child.cpu_seconds > 0  # reaped by process.wait, as the supervisor reaps the recorder
    assert describe_exit(child.process.returncode) == "exited with status 0"
    assert "valid; worst-case bus load 84.0%" in log.read_text()
    assert child.last_words().endswith("(above the CiA 70 % planning guideline)")


def test_a_child_without_a_log_has_no_last_words(tmp_path):
    process = AccountedPopen([sys.executable, "-c", "pass"])
    process.wait()
    assert Child("x", process, tmp_path / "none.log").last_words() == ""


def test_a_failed_child_is_one_line_with_its_own_message_once_and_its_log(tmp_path):
    log = tmp_path / "emulator.log"
    child = spawn_rcm_hil("emulator", ["emulate", "--channel", "no/such"], log)
    assert child.process.wait(timeout=20) == 2
    assert child.failure("before it was ready") == (
        "emulator process exited with status 2 before it was ready: rcm-hil emulate: error: "
        "--channel: rcm_virtual channel 'no/such': must be a plain name (no '/') "
        f"(log: {log})"
    )


def test_stop_escalates_to_sigkill_when_sigterm_is_ignored(tmp_path):
    stubborn = (
        "import signal, time; signal.signal(signal.SIGTERM, signal.SIG_IGN); "
        "print('ready', flush=True); time.sleep(30)"
    )
    process = AccountedPopen([sys.executable, "-c", stubborn], stdout=subprocess.PIPE, text=True)
    try:
        assert process.stdout.readline() == "ready\n"  # SIGTERM is ignored from here on
        child = Child("stubborn", process, tmp_path / "none.log")
        assert child.stop(timeout=0.2) == -signal.SIGKILL
        assert describe_exit(process.returncode) == "killed by SIGKILL"
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
        process.stdout.close()


def test_stop_of_a_cooperative_child_is_its_sigterm_exit(tmp_path):
    process = AccountedPopen([sys.executable, "-c", "import time; time.sleep(30)"])
    child = Child("sleeper", process, tmp_path / "none.log")
    assert child.stop(timeout=5.0) == -signal.SIGTERM
    assert child.stop() == -signal.SIGTERM  # stopping a stopped child changes nothing


# Burns 0.3 s of CPU time (user and system), then exits by itself.
_BURN = """
import os, time
while time.process_time() < 0.3:
    os.getppid()
"""


@pytest.mark.parametrize("reap", ["alive", "wait", "wait with timeout"])
def test_a_child_that_burns_cpu_reports_its_cpu_time_however_it_is_reaped(tmp_path, reap):
    child = Child("burner", AccountedPopen([sys.executable, "-c", _BURN]), tmp_path / "none.log")
    assert child.cpu_seconds is None  # not reaped yet
    if reap == "alive":
        deadline = time.monotonic() + 20.0
        while child.alive() and time.monotonic() < deadline:
            time.sleep(0.01)
    elif reap == "wait":
        child.process.wait()
    else:
        child.process.wait(timeout=20.0)
    assert describe_exit(child.process.returncode) == "exited with status 0"
    # at least what the child measured of itself, at most the wall time it could have had
    assert 0.3 <= child.cpu_seconds < 20.0


def test_wait_with_a_timeout_leaves_a_running_child_running(tmp_path):
    process = AccountedPopen([sys.executable, "-c", "import time; time.sleep(30)"])
    child = Child("sleeper", process, tmp_path / "none.log")
    try:
        with pytest.raises(subprocess.TimeoutExpired):
            process.wait(timeout=0.05)
        assert child.alive() and child.cpu_seconds is None
    finally:
        child.stop(signal.SIGKILL)


def test_a_child_killed_with_sigkill_reports_its_exit_and_cpu_time(tmp_path):
    process = AccountedPopen(
        [sys.executable, "-c", "print('ready', flush=True); import time; time.sleep(30)"],
        stdout=subprocess.PIPE,
        text=True,
    )
    child = Child("emulator", process, tmp_path / "none.log")
    try:
        assert process.stdout.readline() == "ready\n"
        os.kill(child.pid, signal.SIGKILL)  # from outside, as the OOM killer would
        deadline = time.monotonic() + 10.0
        while child.alive() and time.monotonic() < deadline:
            time.sleep(0.01)
        assert not child.alive()
        assert child.failure("during the run") == (
            "emulator process killed by SIGKILL during the run"
        )
        assert child.stop() == -signal.SIGKILL
        assert child.cpu_seconds > 0  # its interpreter's start-up
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
        process.stdout.close()


def _gone(pid: int) -> bool:
    """No such process, or only a zombie left for its new parent (init) to reap."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except FileNotFoundError:
        return True
    return stat.rsplit(")", 1)[1].split()[0] == "Z"


# The intermediate parent: spawns the child as the supervisor does, waits until the child runs
# (its log line is written), prints its pid and dies without any clean-up (os._exit, as after a
# SIGKILL).
_PARENT = """
import os, sys, time
from pathlib import Path
from rcm_hil.supervisor.processes import spawn_rcm_hil
sys.executable = sys.argv[1]  # a stand-in interpreter that lives long enough to be orphaned
log = Path(sys.argv[2])
child = spawn_rcm_hil("sleeper", ["validate"], log)
deadline = time.monotonic() + 10.0
while not log.read_text().endswith("\\n") and time.monotonic() < deadline:
    time.sleep(0.01)
print(child.pid, flush=True)
os._exit(0)
"""


def test_a_spawned_child_dies_when_its_parent_dies(tmp_path):
    # spawn_rcm_hil runs `<sys.executable> -m rcm_hil.cli.main ARGS`; every real subcommand
    # either ends at once or needs a bus, so the stand-in logs its argv and sleeps (exec keeps
    # the pid and the parent-death signal).
    stand_in = tmp_path / "python"
    stand_in.write_text('#!/bin/sh\necho "argv: $* unbuffered=$PYTHONUNBUFFERED"\nexec sleep 30\n')
    stand_in.chmod(0o755)
    log = tmp_path / "sleeper.log"
    parent = subprocess.run(
        [sys.executable, "-c", _PARENT, str(stand_in), str(log)],
        capture_output=True,
        text=True,
        timeout=20,
    )
    assert parent.returncode == 0, parent.stderr
    pid = int(parent.stdout)
    try:
        deadline = time.monotonic() + 5.0
        while not _gone(pid) and time.monotonic() < deadline:
            time.sleep(0.02)
        assert _gone(pid), f"child {pid} outlived its parent"
        assert log.read_text() == "argv: -m rcm_hil.cli.main validate unbuffered=1\n"
    finally:
        if not _gone(pid):
            os.kill(pid, signal.SIGKILL)


def test_exits_within_tells_an_exit_without_reaping_the_child():
    child = AccountedPopen(["sleep", "30"])
    try:
        assert not child.exits_within(0.05)
        child.send_signal(signal.SIGKILL)
        assert child.exits_within(10.0) and child.returncode is None  # not reaped by asking
        assert child.wait(10.0) == -signal.SIGKILL and child.cpu_seconds is not None
    finally:
        child.kill()
        child.wait()
