"""Process faults: their text form and their firing at a bench time, on a real child."""

import subprocess
import time

import pytest

from rcm_hil.supervisor.process_faults import ProcessFault, ProcessFaults


def state_of(pid: int) -> str:
    """The kernel's one-letter state of `pid` (T: stopped, S: sleeping, Z: zombie)."""
    with open(f"/proc/{pid}/stat") as stat:
        return stat.read().rpartition(")")[2].split()[0]


def wait_state(pid: int, wanted: str) -> str:
    deadline = time.monotonic() + 10.0  # a hang check
    while (state := state_of(pid)) != wanted and time.monotonic() < deadline:
        time.sleep(0.01)
    return state


@pytest.fixture
def child():
    process = subprocess.Popen(["sleep", "60"])
    yield process
    process.kill()
    process.wait()


@pytest.mark.parametrize(
    ("text", "fault"),
    [
        (
            "stall:process=controller,at=0.5,duration=0.3",
            ProcessFault("stall", "controller", 0.5, 0.3),
        ),
        ("pause:process=emulator,at=1,duration=0.8", ProcessFault("pause", "emulator", 1.0, 0.8)),
        ("kill:process=recorder,at=2", ProcessFault("kill", "recorder", 2.0)),
        ("interrupt:process=recorder", ProcessFault("interrupt", "recorder")),
    ],
)
def test_the_text_form_gives_the_fault(text, fault):
    assert ProcessFault.parse(text) == fault


@pytest.mark.parametrize(
    ("text", "named"),
    [
        ("stall:process=recorder,duration=1", "recorder"),  # only the controller's loop stalls
        ("kill:process=controller", "controller"),  # the run cannot outlive itself
        ("pause:process=emulator", "duration=None"),  # a pause needs its length
        ("kill:process=emulator,duration=1", "duration=1"),
        ("kill:at=1", "process="),
        ("kill:process=emulator,when=1", "when=1"),
    ],
)
def test_a_fault_that_cannot_be_fired_is_named(text, named):
    with pytest.raises(ValueError) as raised:
        ProcessFault.parse(text)
    assert text in str(raised.value) and named in str(raised.value)


def test_a_kill_fires_once_at_its_bench_time(child):
    fired = []
    faults = ProcessFaults(
        [ProcessFault("kill", "recorder", 0.5)],
        {"recorder": child.pid},
        lambda fault, t: fired.append(t),
    )
    faults(0.499)
    assert fired == [] and child.poll() is None
    faults(0.5)
    faults(0.6)
    assert fired == [0.5] and child.wait(10) == -9


def test_a_pause_stops_the_process_and_resumes_it_after_its_wall_time(child):
    faults = ProcessFaults(
        [ProcessFault("pause", "emulator", 0.0, 1.0)],
        {"emulator": child.pid},
        lambda fault, t: None,
    )
    faults(0.0)
    assert wait_state(child.pid, "T") == "T"  # signals arrive a moment later
    assert wait_state(child.pid, "S") == "S"  # SIGCONT after 1 s of wall time


def test_closing_resumes_what_is_still_paused(child):
    faults = ProcessFaults(
        [ProcessFault("pause", "emulator", 0.0, 60.0)],
        {"emulator": child.pid},
        lambda fault, t: None,
    )
    faults(0.0)
    assert wait_state(child.pid, "T") == "T"  # signals arrive a moment later
    faults.close()
    assert wait_state(child.pid, "S") == "S"


def test_a_fault_for_a_process_the_run_does_not_have_is_refused():
    with pytest.raises(ValueError, match="emulator"):
        ProcessFaults([ProcessFault("kill", "emulator")], {"recorder": 1}, lambda f, t: None)
