"""A run's life cycle: what it holds is released in the reverse order of acquisition, on every
path (an error raised anywhere inside included), with the children stopped in order first."""

import contextlib
import json
import os
import signal
import sys
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest

from drivers.master.network import DriveNetwork
from drivers.transport.local_carrier import MasterLock
from drivers.transport.runtime_dir import socket_dir
from rcm_hil.campaign.in_process import run_in_process
from rcm_hil.config.bench import load_bench_config
from rcm_hil.loop.safety import StopCause
from rcm_hil.recording.reader import read_metadata
from rcm_hil.recording.topics import END_METADATA, LOSS_METADATA, LOST_METADATA, RUN_METADATA
from rcm_hil.supervisor.operator_stop import stop_on_signals
from rcm_hil.supervisor.processes import AccountedPopen, Child
from rcm_hil.supervisor.run import RunStart, _Run, run_bench

pytestmark = pytest.mark.timeout(120)


class _Injected(Exception):
    """The error a test raises inside a run."""


def _held(name: str, released: list[str]) -> contextlib.AbstractContextManager[str]:
    @contextlib.contextmanager
    def resource() -> Iterator[str]:
        yield name
        released.append(name)

    return resource()


def test_an_error_inside_a_run_releases_what_it_holds_in_reverse_order(tmp_path):
    config = load_bench_config(overrides=("duration=0.1",))
    released: list[str] = []
    with pytest.raises(_Injected), _Run(config, tmp_path / "x.mcap", "r-000001", 0) as run:
        assert [run.enter(_held(n, released)) for n in ("lock", "session", "child")] == [
            "lock",
            "session",
            "child",
        ]
        raise _Injected
    assert released == ["child", "session", "lock"]
    run.close()  # a second close releases nothing twice
    assert released == ["child", "session", "lock"]


def _sleeper(tmp_path: Path) -> Child:
    process = AccountedPopen([sys.executable, "-c", "import time; time.sleep(60)"])
    return Child("sleeper", process, tmp_path / "sleeper.log")


def test_a_child_still_running_at_the_end_of_its_with_is_killed_and_reaped(tmp_path):
    with pytest.raises(_Injected), _sleeper(tmp_path) as child:
        assert child.alive()
        raise _Injected
    assert child.process.returncode == -signal.SIGKILL
    assert child.cpu_seconds is not None  # reaped with its account


def test_a_child_that_ended_keeps_its_own_exit(tmp_path):
    with Child("quick", AccountedPopen([sys.executable, "-c", "exit(3)"]), tmp_path / "q") as child:
        child.process.wait(20)
    assert child.process.returncode == 3


def test_the_operators_signals_latch_a_stop_inside_the_with_only():
    causes: list[StopCause] = []
    before = signal.getsignal(signal.SIGTERM)
    with stop_on_signals(causes.append):
        os.kill(os.getpid(), signal.SIGTERM)
        os.kill(os.getpid(), signal.SIGINT)
    assert causes == [StopCause("operator stop", "SIGTERM"), StopCause("operator stop", "SIGINT")]
    assert signal.getsignal(signal.SIGTERM) is before


def test_in_another_thread_the_processs_own_handlers_stay():
    before = signal.getsignal(signal.SIGTERM)
    seen = []

    def run() -> None:
        with stop_on_signals(lambda cause: None):
            seen.append(signal.getsignal(signal.SIGTERM))

    thread = threading.Thread(target=run)
    thread.start()
    thread.join()
    assert seen == [before]


def _boot_fails(self: DriveNetwork) -> None:
    raise _Injected("the boot raised")


def test_an_error_in_a_bench_run_stops_the_children_in_order_then_releases_the_rest(
    tmp_path, monkeypatch
):
    """Not a failure the run reports (a `_RunFailed`): an error that unwinds it. The children
    are still stopped in order (the recorder ends its file by itself, after the controller's
    end-of-run message), none is left running, the channel's master lock is free and the
    run's directory is gone."""
    monkeypatch.setattr(DriveNetwork, "boot", _boot_fails)
    config = load_bench_config(overrides=("duration=0.1", "clock.mode=lockstep"))
    started: list[RunStart] = []
    mcap = tmp_path / "failed.mcap"
    with pytest.raises(_Injected):
        run_bench(config, mcap, announce=started.append)
    (start,) = started
    metadata = read_metadata(mcap)
    assert LOSS_METADATA in metadata  # the recorder's summary: it finished the file
    assert f"{END_METADATA}.controller" in metadata and LOST_METADATA not in metadata
    assert f"{END_METADATA}.emulator" in metadata  # the emulator was asked, not killed
    pids = json.loads(metadata[RUN_METADATA]["pids"])
    for role in ("recorder", "emulator"):
        with pytest.raises(ChildProcessError):  # reaped: no longer this process's child
            os.waitpid(pids[role], os.WNOHANG)
    assert not (socket_dir() / start.run_id).exists()
    MasterLock(start.channel).close()  # free: the run's lock went with it


def test_an_error_in_an_in_process_run_still_ends_its_recording(tmp_path, monkeypatch):
    monkeypatch.setattr(DriveNetwork, "boot", _boot_fails)
    config = load_bench_config(overrides=("duration=0.1", "clock.mode=lockstep"))
    mcap = tmp_path / "failed.mcap"
    with pytest.raises(_Injected):
        run_in_process(config, mcap)
    metadata = read_metadata(mcap)
    assert LOSS_METADATA in metadata
    assert {f"{END_METADATA}.controller", f"{END_METADATA}.emulator"} <= set(metadata)
