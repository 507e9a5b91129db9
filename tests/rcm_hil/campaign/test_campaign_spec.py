"""Campaign files: strict loading (exit 2, one line naming the file and the key) and the runs a
file stands for (every controller under every condition, a seed each, the plant changed and
the controller's model not)."""

from pathlib import Path

import pytest

from plant_emulator.params import default_plant_params
from rcm_hil.campaign.spec import load_campaign, plan_runs
from rcm_hil.cli.main import main
from rcm_hil.config.bench import load_bench_config

CONFIGS = Path(__file__).resolve().parents[3] / "configs"
PAPER = CONFIGS / "campaigns" / "paper.yaml"
GOOD = {
    "bench": f"bench: {CONFIGS}/bench.yaml",
    "duration": "duration: 1.0",
    "trajectory": f"trajectory: {{include: {CONFIGS}/trajectories/sinusoid.yaml}}",
    "controllers": "controllers:\n  - {type: pid}\n  - {type: fsmcc}",
    "conditions": "conditions:\n  - name: nominal",
}


def write(tmp_path: Path, **changes: str) -> Path:
    path = tmp_path / "c.yaml"
    path.write_text(
        "\n".join(changes.get(key, text) for key, text in GOOD.items())
        + "\n"
        + changes.get("extra", "")
    )
    return path


def test_the_paper_campaign_is_every_controller_under_every_condition_with_a_seed_each():
    runs = plan_runs(load_campaign(PAPER), PAPER)
    assert [(r.condition, r.controller) for r in runs] == [
        (c, k) for c in ("nominal", "mismatch", "friction x2") for k in ("pid", "smc", "fsmcc")
    ]
    assert [r.seed for r in runs] == list(range(9))
    assert [r.config.faults.seed for r in runs] == list(range(9))
    assert len({r.mcap_name for r in runs}) == 9
    bench = load_bench_config()
    plant = default_plant_params()
    for run in runs:
        assert run.config.clock.mode == "lockstep"
        assert run.config.model == bench.model  # the controller is never told
        assert run.config.trajectory == bench.trajectory
    nominal, mismatch, friction = runs[0].config, runs[3].config, runs[6].config
    assert nominal.emulator.plant == bench.emulator.plant
    for link, truth in zip(mismatch.emulator.plant.links, plant.links, strict=True):
        assert link.mass == pytest.approx(1.2 * truth.mass)
        assert link.inertia == pytest.approx(tuple(1.2 * i for i in truth.inertia))
    assert mismatch.emulator.plant.joints == plant.joints
    for joint, truth in zip(friction.emulator.plant.joints, plant.joints, strict=True):
        assert joint.friction.coulomb == 2 * truth.friction.coulomb
        assert joint.friction.viscous == 2 * truth.friction.viscous
        assert joint.motor == truth.motor
    assert friction.emulator.plant.links == plant.links


def test_a_duration_given_overrides_the_files():
    runs = plan_runs(load_campaign(PAPER), PAPER, 0.5)
    assert {r.config.duration for r in runs} == {0.5}


@pytest.mark.parametrize(
    ("changes", "key"),
    [
        ({"controllers": "controllers:\n  - {type: lqr}"}, "controllers[0].type"),
        ({"trajectory": "trajectory: {type: spiral}"}, "trajectory.type"),
        ({"extra": "jobs: 4\n"}, "jobs"),
        ({"duration": "duration: fast"}, "duration"),
        (
            {"conditions": "conditions:\n  - name: a\n    friction_scale: -1"},
            "conditions[0].friction_scale",
        ),
        ({"conditions": "conditions:\n  - {name: a}\n  - {name: a}"}, "each name once"),
        ({"controllers": "controllers:\n  - {type: pid}\n  - {type: pid}"}, "each type once"),
        ({"conditions": "conditions: []"}, "at least one"),
        ({"duration": "duration: 1.0\nduration: 2.0"}, "duplicate key"),
        (
            {"controllers": "controllers:\n  - {type: pid, params: {kp: x}}"},
            "controllers[0].params",
        ),
        ({"bench": "bench: nowhere.yaml"}, "bench"),
    ],
)
def test_a_bad_campaign_file_is_one_line_naming_the_file_and_key_and_exit_2(
    tmp_path, capsys, changes, key
):
    path = write(tmp_path, **changes)
    assert main(["campaign", str(path), "--out", str(tmp_path / "out")]) == 2
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith(f"rcm-hil campaign: error: {path}"), lines[0]
    assert key in lines[0]
    assert not (tmp_path / "out").exists()  # refused before anything


@pytest.mark.parametrize("mode", [[], ["--in-process"]])
def test_a_trajectory_no_run_may_follow_is_one_line_and_exit_2_before_any_run(
    tmp_path, capsys, mode
):
    path = write(
        tmp_path,
        trajectory="trajectory: {type: sinusoid, params: {amplitude: "
        "[0.3, 0.3, 0.015], frequency_hz: [2.0, 0.25, 0.25], offset: [0, 0, 0.1]}}",
    )
    assert main(["campaign", str(path), "--out", str(tmp_path / "out"), *mode]) == 2
    lines = capsys.readouterr().err.splitlines()
    assert lines == [
        "rcm-hil campaign: error: joint 5: rotary speed 3.76991 rad/s exceeds "
        "the limit 1.0472 rad/s at t = 0.0000 s"
    ]
    assert not (tmp_path / "out").exists()  # refused before anything
