"""`rcm-hil stop` from another terminal ends a running run as a protective stop, as
Ctrl-C in its own terminal does (real processes, real Zenoh, a real MCAP).

Each test gives its processes a runtime directory of their own (XDG_RUNTIME_DIR), so that
`rcm-hil stop` without a run id finds this test's run only, never another run on the machine.
"""

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from rcm_hil.recording.reader import read_run
from tests.integration.bench_runs import wait_for, wait_until_cycling

pytestmark = pytest.mark.timeout(180)


@pytest.fixture
def env():
    # short: the run's router socket <dir>/rcm-hil/<run id>/zenoh.sock must fit sun_path
    runtime = tempfile.mkdtemp(prefix="rs", dir="/tmp")
    yield {**os.environ, "XDG_RUNTIME_DIR": runtime}
    shutil.rmtree(runtime, ignore_errors=True)


def rcm_hil(env, *args, **kwargs):
    return [sys.executable, "-m", "rcm_hil.cli.main", *args], {
        "env": env,
        "text": True,
        "stdin": subprocess.DEVNULL,
        **kwargs,
    }


def stop(env, *args) -> subprocess.CompletedProcess:
    command, options = rcm_hil(env, "stop", *args, capture_output=True, timeout=90)
    return subprocess.run(command, **options)


@pytest.mark.parametrize("by_id", [False, True])
def test_rcm_hil_stop_ends_a_running_run_as_a_protective_stop(tmp_path, env, by_id):
    out = tmp_path / "long.mcap"
    command, options = rcm_hil(
        env,
        "run",
        "--clock",
        "lockstep",
        "--duration",
        "600",
        "--out",
        str(out),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    run = subprocess.Popen(command, **options)
    try:
        wait_until_cycling(out, run)
        [run_dir] = wait_for(
            lambda: list(Path(env["XDG_RUNTIME_DIR"]).glob("rcm-hil/*/zenoh.sock")),
            30,
            "the run's router socket",
        )
        run_id = run_dir.parent.name
        stopped = stop(env, *(["--run-id", run_id] if by_id else []))
        assert stopped.returncode == 0, stopped.stdout + stopped.stderr
        assert stopped.stdout.splitlines()[0].startswith(f"run {run_id}: operator stop sent")
        assert stopped.stdout.splitlines()[-1] == f"run {run_id}: ended"
        stdout, stderr = run.communicate(timeout=60)
    finally:
        if run.poll() is None:
            run.kill()
            run.wait()
    assert run.returncode == 1, stdout + stderr
    verdict = stdout.strip().splitlines()[-1]
    assert verdict.startswith("PROTECTIVE STOP at ")
    cause = "operator stop: rcm-hil stop by "
    assert cause in verdict and "(pid " in verdict, verdict
    log = read_run(out)
    assert log.complete, log.loss
    stops = [e["message"] for e in log.channels["/events"] if e["name"] == "protective stop"]
    assert len(stops) == 1 and stops[0].startswith(cause), stops
    assert "/stop" not in log.channels  # a command to the run, not recorded as telemetry
    # every drive stopped: none is left in operation enabled
    for node in (5, 6, 7):
        assert log.channels[f"/drives/{node}/status"][-1]["state"] != "operation enabled"


def test_no_run_found_is_one_line_and_exit_2(env):
    stopped = stop(env)
    assert stopped.returncode == 2
    assert stopped.stdout == ""
    assert stopped.stderr.strip().splitlines() == [
        f"rcm-hil stop: error: {env['XDG_RUNTIME_DIR']}/rcm-hil/*/zenoh.sock: no live run found"
    ]
    stopped = stop(env, "--run-id", "20261216T000000Z-abcdef")
    assert stopped.returncode == 2
    assert stopped.stderr.strip().splitlines() == [
        f"rcm-hil stop: error: {env['XDG_RUNTIME_DIR']}/rcm-hil/20261216T000000Z-abcdef/"
        f"zenoh.sock: no live run 20261216T000000Z-abcdef found"
    ]
