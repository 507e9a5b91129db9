"""The torque the drives report (0x6077, TPDO2) reaches /controller/state in joint
units, in a real lockstep run against the emulator."""

import pytest

from rcm_hil.config.bench import load_bench_config
from rcm_hil.hardware.transmission import (
    joint_torque_to_permille,
    permille_to_joint_torque,
)
from rcm_hil.recording.reader import read_run
from tests.integration.bench_runs import rcm_hil

pytestmark = pytest.mark.timeout(120)
MAX_PERMILLE = 2000  # configs/bench.yaml, every joint
TRANSMISSIONS = tuple(j.transmission for j in load_bench_config().joints)  # the run's config


def quantised(tau):
    """The joint torque the drive is sent for τ: rounded to ‰ of rated, back through N."""
    return [
        permille_to_joint_torque(joint_torque_to_permille(t, p, MAX_PERMILLE), p)
        for t, p in zip(tau, TRANSMISSIONS, strict=True)
    ]


def test_torque_actual_is_the_command_the_drive_applied_over_the_last_period(tmp_path):
    out = tmp_path / "run.mcap"
    result = rcm_hil(
        "run",
        "--clock",
        "lockstep",
        "--duration",
        "0.3",
        "--controller",
        "fsmcc",
        "--out",
        str(out),
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert (
        "drive torque limit (statusword bit 11), cycles: joint 5 0, joint 6 0, joint 7 0"
        in result.stdout
    )
    states = read_run(out).channels["/controller/state"]
    assert len(states) == 300
    # Cycle k computes τ_k from the sample of SYNC k; it goes out with SYNC k+1, where the
    # drive applies it until SYNC k+2, whose TPDO2 reports it: τ_actual(k+2) = Q(τ_k), Q the
    # ‰ rounding (the current loop's lag, e^−10 of a step over a period, is far below 1 ‰).
    # Cycles 0 and 1 report the zero torque of the enable cycles before tracking.
    assert states[0]["tau_actual"] == states[1]["tau_actual"] == [0.0, 0.0, 0.0]
    for k in range(len(states) - 2):
        assert states[k + 2]["tau_actual"] == quantised(states[k]["tau"]), k
    assert any(t != 0.0 for m in states for t in m["tau_actual"])


def test_a_drive_limiting_its_torque_is_counted_recorded_and_reported(tmp_path):
    # node 6 lowers its own 0x6072 to 50 ‰ (3.7 N·m at the joint) at bench time 0.2 s, below
    # the 2000 ‰ the master clamps to: the drive clamps, and says so with statusword bit 11
    out = tmp_path / "limited.mcap"
    result = rcm_hil(
        "run",
        "--clock",
        "lockstep",
        "--duration",
        "0.5",
        "--controller",
        "fsmcc",
        "--inject",
        "torque_limit:node=6,at=0.2,permille=50",
        "--out",
        str(out),
    )
    log = read_run(out)
    states = log.channels["/controller/state"]
    limited = [m for m in states if m["t"] >= 0.2 - 1e-9]  # the cycles of SYNC 0.2 s on
    assert result.returncode == 0, result.stdout + result.stderr
    assert (
        f"drive torque limit (statusword bit 11), cycles: joint 5 0, joint 6 "
        f"{len(limited)}, joint 7 0"
    ) in result.stdout
    said = [
        (e["t"], e["name"], e["message"])
        for e in log.channels["/events"]
        if e["name"].startswith("torque limit")
    ]
    assert said == [
        (
            0.2,
            "torque limited",
            "node 6: the drive limits its torque (statusword bit 11, internal limit active)",
        )
    ]
    joint6 = TRANSMISSIONS[1]
    # from the SYNC after 0.2 s on, joint 6 reports what it applied: the command, clamped
    for k, m in enumerate(states):
        if m["t"] > 0.2 + 1e-9:
            permille = joint_torque_to_permille(states[k - 2]["tau"][1], joint6, MAX_PERMILLE)
            assert m["tau_actual"][1] == permille_to_joint_torque(
                max(-50, min(50, permille)), joint6
            ), k
    assert any(abs(m["tau"][1]) > 3.8 for m in limited)  # it did cut the command
