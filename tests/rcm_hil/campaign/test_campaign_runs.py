"""The paper campaign's nominal runs through the in-process path (a short duration): what the
controller study claims and the old in-process simulation's tests asserted, now of the bench's
own loop: every controller keeps the error bounded, FSMCC tracks joints 5 and 6 better than
SMC; and a run's result carries its metrics and the process that ran it."""

import os
from pathlib import Path

import pytest

from rcm_hil.campaign.runner import CLAMPED, execute
from rcm_hil.campaign.spec import load_campaign, plan_runs

PAPER = Path(__file__).resolve().parents[3] / "configs" / "campaigns" / "paper.yaml"
DURATION = 2.0  # s: half a period of the default sinusoid, past the start-up transient
# No controller lets the error grow to the size of the motion itself (0.3 rad on joints 5, 6;
# 15 mm on joint 7).
BOUND = (0.3, 0.3, 0.015)


@pytest.fixture(scope="module")
def nominal(tmp_path_factory):
    out = tmp_path_factory.mktemp("campaign")
    runs = [r for r in plan_runs(load_campaign(PAPER), PAPER, DURATION) if r.condition == "nominal"]
    return {r.controller: execute(r, str(out), in_process=True) for r in runs}


def test_every_controller_keeps_the_error_bounded(nominal):
    assert set(nominal) == {"pid", "smc", "fsmcc"}
    for result in nominal.values():
        assert result.failure is None
        for joint, bound in zip(("j5", "j6", "j7"), BOUND, strict=True):
            assert 0.0 < result.value(f"max_error.{joint}") < bound


def test_fsmcc_tracks_joints_5_and_6_better_than_smc(nominal):
    for joint in ("j5", "j6"):
        assert nominal["fsmcc"].value(f"rms_error.{joint}") < nominal["smc"].value(
            f"rms_error.{joint}"
        )


def test_a_result_says_where_it_ran_and_what_it_clamped(nominal):
    result = nominal["pid"]
    assert result.pid == os.getpid()
    assert result.value(CLAMPED) == 0.0
    assert Path(result.mcap_path).is_file()
    assert result.analysis is not None and result.analysis.info.run_id == result.run_id
