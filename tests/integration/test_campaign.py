"""`rcm-hil campaign` as a user runs it (real subprocesses): the in-process runs and the full
bench's (recorder, emulator, virtual bus, Zenoh) give the same controller values, identical
in lockstep, and the same table; on a Dask cluster (a LocalCluster on 127.0.0.1 started here)
the same table again, its runs done in the cluster's worker processes."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rcm_hil.recording.reader import read_run
from tests.integration.bench_runs import rcm_hil, state_values

pytestmark = pytest.mark.timeout(600)
CONFIGS = Path(__file__).resolve().parents[2] / "configs"
DURATION = 1.0  # s of bench time per run


def campaign_file(folder: Path, controllers: list[str], conditions: str) -> Path:
    path = folder / "campaign.yaml"
    includes = "\n".join(f"  - {{include: {CONFIGS}/controllers/{c}.yaml}}" for c in controllers)
    path.write_text(
        f"bench: {CONFIGS}/bench.yaml\nduration: {DURATION}\n"
        f"trajectory: {{include: {CONFIGS}/trajectories/sinusoid.yaml}}\n"
        f"controllers:\n{includes}\nconditions:\n{conditions}\nseed: 3\n"
    )
    return path


def run_campaign(path: Path, out: Path, *options: str) -> list[dict]:
    done = rcm_hil("campaign", str(path), "--out", str(out), *options, timeout=400)
    assert done.returncode == 0, done.stdout + done.stderr
    return json.loads((out / "results.json").read_text())


def truth_values(path: Path) -> list[dict]:
    return read_run(path).channels["/plant/truth"]


def frames(path: Path) -> list[tuple]:
    """The CAN frames of a recording by bench time (the order within a cycle is the order the
    recorder read the senders in)."""
    return sorted((m["t"], m["id"], m["data"]) for m in read_run(path).channels["/can/frames"])


def test_in_process_and_full_bench_runs_give_the_same_controller_values(tmp_path):
    path = campaign_file(
        tmp_path,
        ["pid", "fsmcc"],
        "  - name: nominal\n  - name: friction x2\n    friction_scale: 2.0",
    )
    # one run at a time over the full bench: three processes each, on a shared 2-core machine
    bench = run_campaign(path, tmp_path / "bench", "--jobs", "1")
    local = run_campaign(path, tmp_path / "local", "--jobs", "2", "--in-process")
    assert len(bench) == len(local) == 4
    cycles = round(DURATION / 0.001)
    for b, i in zip(bench, local, strict=True):
        assert (b["controller"], b["condition"], b["seed"]) == (
            i["controller"],
            i["condition"],
            i["seed"],
        )
        assert b["failure"] is None and i["failure"] is None
        assert b["run_id"] != i["run_id"]
        states = state_values(Path(i["mcap"]))
        assert len(states) == cycles
        assert states == state_values(Path(b["mcap"])), (b["mcap"], i["mcap"])
        assert truth_values(Path(i["mcap"]))[:cycles] == truth_values(Path(b["mcap"]))[:cycles]
        assert frames(Path(i["mcap"])) == frames(Path(b["mcap"]))  # boot to shut-down
        assert read_run(Path(i["mcap"])).complete
    # the two conditions differ (the doubled friction reached the plant)
    assert state_values(Path(local[0]["mcap"])) != state_values(Path(local[2]["mcap"]))
    assert (tmp_path / "bench" / "report.txt").read_text() == (
        tmp_path / "local" / "report.txt"
    ).read_text()
    # every metric side by side, as `rcm-hil compare` gives it, the bus figures too
    for side in ("bench", "local"):
        text = (tmp_path / side / "comparison.txt").read_text()
        assert "rms_error.j5" in text and "can_sync_frames" in text


def test_a_campaign_on_a_dask_cluster_gives_the_local_table_from_its_workers(tmp_path):
    distributed = pytest.importorskip("distributed")
    path = campaign_file(tmp_path, ["pid", "smc", "fsmcc"], "  - name: nominal")
    run_campaign(path, tmp_path / "local", "--in-process")
    with (
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            worker_dashboard_address=None,
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        workers = set(client.run(lambda: __import__("os").getpid()).values())
        remote = run_campaign(
            path, tmp_path / "cluster", "--in-process", "--cluster", cluster.scheduler_address
        )
    assert (tmp_path / "cluster" / "report.txt").read_text() == (
        tmp_path / "local" / "report.txt"
    ).read_text()
    assert len(remote) == 3
    for result in remote:  # run by the cluster's workers, not by the campaign's process
        assert result["pid"] in workers
        metadata = read_run(Path(result["mcap"])).metadata["run"]
        assert json.loads(metadata["pids"])["controller"] == result["pid"]


def test_ctrl_c_starts_no_further_run_and_reports_what_was_done(tmp_path):
    path = campaign_file(
        tmp_path,
        ["pid", "smc", "fsmcc"],
        "  - name: nominal\n  - name: friction x2\n    friction_scale: 2.0\n"
        "  - name: mismatch\n    plant_inertia_scale: 1.2",
    )
    out = tmp_path / "out"
    # its own process group, as a terminal's Ctrl-C reaches the whole foreground job
    campaign = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "rcm_hil.cli.main",
            "campaign",
            str(path),
            "--in-process",
            "--jobs",
            "1",
            "--out",
            str(out),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        stdin=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 120  # a hang check
        while not list(out.glob("01_*.mcap")) and time.monotonic() < deadline:
            time.sleep(0.05)  # the second run has started: the first is done
        os.killpg(campaign.pid, signal.SIGINT)
        stdout, stderr = campaign.communicate(timeout=120)
    finally:
        if campaign.poll() is None:
            os.killpg(campaign.pid, signal.SIGKILL)
    assert campaign.returncode == 1, stdout + stderr
    assert "Traceback" not in stdout + stderr
    results = json.loads((out / "results.json").read_text())
    assert 2 <= len(results) < 9
    assert f"STOPPED by Ctrl-C: {len(results)} of 9 runs done" in stdout
    for result in results:  # the run under way finished, its recording whole
        assert result["failure"] is None
        assert read_run(Path(result["mcap"])).complete
    assert len(list(out.glob("*.mcap"))) == len(results)  # none started after
