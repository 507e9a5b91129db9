"""A user's controller, in a package of its own found through the entry-point group, runs in a
real `rcm-hil run`; a broken one stops the run before it starts, naming the entry point."""

import os
import subprocess
import sys

import pytest

from rcm_hil.recording.reader import read_run
from tests.rcm_hil.controllers.test_registry_entry_points import write_package

pytestmark = pytest.mark.timeout(120)


def run_with(site, *args):
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(site), *filter(None, [os.environ.get("PYTHONPATH")])]),
    }
    return subprocess.run(
        [sys.executable, "-m", "rcm_hil.cli.main", "run", *args],
        capture_output=True,
        text=True,
        timeout=100,
        env=env,
        stdin=subprocess.DEVNULL,
    )


def test_a_user_controller_runs_on_the_bench(tmp_path):
    write_package(tmp_path / "site", "pd", "[rcm_hil.controllers]\npd = pd_ctl:PdController\n")
    out = tmp_path / "pd.mcap"
    result = run_with(
        tmp_path / "site",
        "--clock",
        "lockstep",
        "--duration",
        "0.2",
        "--controller",
        "pd",
        "--out",
        str(out),
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert "pd on sinusoid" in result.stdout
    log = read_run(out)
    assert log.complete
    states = log.channels["/controller/state"]
    assert len(states) >= 199
    kp, kd = (400.0, 400.0, 40000.0), (40.0, 40.0, 4000.0)  # PdParams' defaults
    for m in states:  # the recorded command is the user's law on the recorded measurement
        assert m["tau"] == [
            -kp[i] * (m["q"][i] - m["q_ref"][i]) - kd[i] * (m["dq"][i] - m["dq_ref"][i])
            for i in range(3)
        ]


def test_a_broken_entry_point_is_one_line_and_exit_2(tmp_path):
    write_package(tmp_path / "site", "bad", "[rcm_hil.controllers]\nbad = bad_ctl.gone:X\n")
    result = run_with(
        tmp_path / "site",
        "--clock",
        "lockstep",
        "--duration",
        "0.2",
        "--controller",
        "fsmcc",
        "--out",
        str(tmp_path / "x.mcap"),
    )
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        "rcm-hil run: error: entry point rcm_hil.controllers: bad = bad_ctl.gone:X (from "
        "bad-ctl 1.0): cannot be loaded: ModuleNotFoundError: No module named 'bad_ctl.gone'"
    ]
    assert not (tmp_path / "x.mcap").exists()
