"""`rcm-hil` as the user runs it: exit 0 ok, 2 bad input with a message naming the file, key or
joint and no traceback (docs/architecture.md §9, §10). Nothing here starts a bus or a child
process."""

import subprocess
import sys
from pathlib import Path

import pytest

from rcm_hil.config.bench import DEFAULT_CONFIG

pytestmark = pytest.mark.timeout(60)


def rcm_hil(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "rcm_hil.cli.main", *args],
        capture_output=True,
        text=True,
        timeout=30,
        stdin=subprocess.DEVNULL,
    )


def assert_bad_input(result: subprocess.CompletedProcess, command: str) -> str:
    assert result.returncode == 2, result.stdout + result.stderr
    assert "Traceback" not in result.stderr
    assert result.stderr.startswith(f"rcm-hil {command}: error: ")
    return result.stderr


def test_validate_of_the_default_configuration_succeeds():
    result = rcm_hil("validate")
    assert result.returncode == 0, result.stderr
    assert result.stdout == (
        f"{DEFAULT_CONFIG}: valid; worst-case bus load 84.0% of each cycle "
        "(above the CiA 70 % planning guideline)\n"
    )


def test_a_value_out_of_range_names_file_and_key():
    stderr = assert_bad_input(rcm_hil("validate", "--set", "duration=-1"), "validate")
    assert f"{DEFAULT_CONFIG}: duration: " in stderr
    assert "configs/bench.yaml" in stderr and "below the minimum" in stderr


@pytest.mark.parametrize("command", ["validate", "run"])
def test_a_trajectory_beyond_the_envelope_names_the_joint(command, tmp_path):
    # 50 mm at 0.25 Hz on joint 7: peak 2π·0.25·0.05 = 79 mm/s, over the 30 mm/s limit.
    args = ["--set", "trajectory.params.amplitude=[0.3, 0.3, 0.05]"]
    if command == "run":
        args += ["--out", str(tmp_path / "never.mcap")]
    stderr = assert_bad_input(rcm_hil(command, *args), command)
    assert "joint 7" in stderr and "exceeds the limit 0.03" in stderr
    assert list(tmp_path.iterdir()) == []  # a run refuses before it creates anything


@pytest.mark.parametrize("command", ["validate", "run"])
def test_a_trajectory_beyond_the_position_limits_names_the_joint(command, tmp_path):
    # 1.4 rad at 0.05 Hz on joint 6 (peak speed 0.44 rad/s): past safety.q_max's 1.2 rad
    args = [
        "--set",
        "trajectory.params.amplitude=[0.3, 1.4, 0.015]",
        "--set",
        "trajectory.params.frequency_hz=[0.25, 0.05, 0.25]",
    ]
    if command == "run":
        args += ["--out", str(tmp_path / "never.mcap")]
    stderr = assert_bad_input(rcm_hil(command, *args), command)
    assert "joint 6: position" in stderr and "exceeds the limit 1.2 rad" in stderr
    assert list(tmp_path.iterdir()) == []


def test_info_of_a_file_that_is_not_mcap_names_it(tmp_path):
    garbage = tmp_path / "garbage.mcap"
    garbage.write_bytes(b"this is not an MCAP file\n" * 10)
    stderr = assert_bad_input(rcm_hil("info", str(garbage)), "info")
    assert str(garbage) in stderr and "MCAP" in stderr


def test_info_of_a_missing_file_names_it(tmp_path):
    missing = tmp_path / "missing.mcap"
    stderr = assert_bad_input(rcm_hil("info", str(missing)), "info")
    assert str(missing) in stderr


def test_run_on_a_bus_too_slow_for_the_cycle_refuses_before_starting(tmp_path: Path):
    out = tmp_path / "never.mcap"
    result = rcm_hil("run", "--set", "bus.bitrate=500000", "--out", str(out))
    stderr = assert_bad_input(result, "run")
    assert "840 bits" in stderr and "500000 bit/s" in stderr and "168%" in stderr
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_run_on_a_bus_too_slow_names_the_bus_load():
    stderr = assert_bad_input(rcm_hil("run", "--set", "bus.bitrate=500000"), "run")
    assert "bus load" in stderr.lower() and "bus.bitrate" in stderr


def test_an_unknown_override_key_on_run_is_bad_input():
    stderr = assert_bad_input(rcm_hil("run", "--set", "bus.bitrat=500000"), "run")
    assert "bus.bitrat" in stderr and "unknown key" in stderr


def test_a_bad_command_line_is_exit_2():
    result = rcm_hil("run", "--clock", "sometimes")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "invalid choice: 'sometimes'" in result.stderr


@pytest.mark.parametrize("command", ["run", "emulate"])
def test_an_unknown_bus_interface_is_bad_input(command):
    stderr = assert_bad_input(rcm_hil(command, "--bus", "nosuch"), command)
    assert "no python-can interface 'nosuch'" in stderr and "socketcan" in stderr


def test_run_refuses_an_output_that_is_a_directory(tmp_path):
    stderr = assert_bad_input(rcm_hil("run", "--out", str(tmp_path)), "run")
    assert f"--out: {tmp_path} is a directory" in stderr


def test_run_refuses_a_duration_of_zero():
    stderr = assert_bad_input(rcm_hil("run", "--duration", "0"), "run")
    assert "duration" in stderr


def test_output_into_a_closed_pipe_ends_quietly(tmp_path):
    # `rcm-hil validate | head -0`: the reader is gone before the first line.
    reader_gone = subprocess.run(
        f"{sys.executable} -m rcm_hil.cli.main validate | head -c 0",
        shell=True,
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert reader_gone.returncode == 0
    assert "Traceback" not in reader_gone.stderr and "BrokenPipe" not in reader_gone.stderr
