"""Holding brakes and homing on the whole bench, lockstep runs of `rcm-hil run` in a
subprocess, asserted from the recording: the plant's truth and the raw `/can/frames`."""

import math
import re

import pytest

from rcm_hil.recording.reader import read_run
from tests.integration.bench_runs import rcm_hil

pytestmark = pytest.mark.timeout(180)

STOP_AT = 0.5  # s: node 5 faults; joint 6 is then at 0.21 rad, where gravity (7.1 N·m)
# exceeds its static friction (6 N·m): only a brake holds it.
INJECT = f"emcy:node=5,at={STOP_AT},code=0x2310"
ENGAGE_DELAY = 0.020  # s: the emulated drive's default
BRAKE_CHECK = 0.2  # s: the bench's cycles after the stop (rcm_hil.hardware.cia402_system)
REST_WITHIN = 0.005  # s: a closed brake (148 N·m at joint 6) stops 0.33 rad/s in 2 ms
NO_BRAKES = [
    arg
    for j in range(3)
    for arg in (
        "--set",
        f"emulator.drives.{j}.brake=null",
        "--set",
        f"joints.{j}.drive.profile.brake=null",
    )
]
COUNTS_PER_RAD_6 = 4096 * 370.0 / (2.0 * math.pi)  # joint 6: encoder × reducer


def _run(tmp_path, name: str, *args: str, duration: float = 1.0):
    out = tmp_path / f"{name}.mcap"
    result = rcm_hil(
        "run",
        "--bus",
        "virtual",
        "--clock",
        "lockstep",
        "--duration",
        str(duration),
        *args,
        "--out",
        str(out),
    )
    assert "Traceback" not in result.stderr, result.stderr
    return result, read_run(out)


def _words(log, can_id: int) -> list[tuple[float, int]]:
    """(bench time, first u16) of each frame of `can_id`: statusword, controlword."""
    return [
        (f["t"], int.from_bytes(bytes.fromhex(f["data"])[:2], "little"))
        for f in log.channels["/can/frames"]
        if f["id"] == can_id and not f["error"]
    ]


def _stop(tmp_path, name: str, *args: str):
    """A run stopped by node 5's EMCY: its log, the stop's bench time, and how far joint 6
    moved (rad) from where it stopped, over the rest of /plant/truth. The sinusoid has it at
    0.33 rad/s then; its drive keeps its last torque through the brake's engage delay after
    the quick stop, then the closed brake stops it: where it came to rest is where it stopped
    (without a brake: the same time after the stop)."""
    result, log = _run(tmp_path, name, "--inject", INJECT, *args)
    assert result.returncode == 1 and "PROTECTIVE STOP" in result.stdout, result.stdout
    [stop] = [e["t"] for e in log.channels["/events"] if e["name"] == "protective stop"]
    truth = log.channels["/plant/truth"]
    closed = next((t for t, w in _words(log, 0x286) if t >= stop and w & 0x4000), None)
    if closed is None:
        stopped = stop + ENGAGE_DELAY + REST_WITHIN
    else:
        stopped = next(m["t"] for m in truth if m["t"] >= closed and m["dq"][1] == 0.0)
        assert stopped - closed <= REST_WITHIN  # the brake stops it at once
    after = [m for m in truth if m["t"] >= stopped]
    assert after[0]["t"] == pytest.approx(stopped) and after[-1]["t"] >= stop + BRAKE_CHECK
    q6 = after[0]["q"][1]
    return log, stop, max(abs(m["q"][1] - q6) for m in after)


def test_a_protective_stop_engages_the_brakes_before_disable_and_joint_6_stays(tmp_path):
    log, stop, drift = _stop(tmp_path, "braked")
    assert drift < 1e-3  # rad, within 1 mrad of where it stopped, to the end of the file
    for node in (5, 6, 7):
        controlwords = [(t, w) for t, w in _words(log, 0x200 + node) if t > stop]
        assert controlwords[0][1] == 0x02  # quick stop first
        disable = next(t for t, w in controlwords if w == 0x00)
        # Node 5 left operation enabled by its own fault, the others by the quick stop.
        statuswords = [(t, w) for t, w in _words(log, 0x280 + node) if t >= stop - 0.005]
        left = next(t for t, w in statuswords if w & 0x6F != 0x27)
        # Bit 14 (brake closed) reported out of operation enabled, the engage delay after the
        # drive left it (bench time counts whole cycles), and before the disable…
        closed = next(t for t, w in statuswords if w & 0x4000 and w & 0x6F != 0x27)
        assert left + ENGAGE_DELAY - 0.0015 <= closed < disable, (node, left, closed, disable)
        # …and the drive never without power and without a brake in between.
        assert all(w & 0x4000 for t, w in statuswords if w & 0x4F == 0x40), node
        # Brake closed in switch on disabled (node 5: in fault, which only an operator resets).
        assert statuswords[-1][1] == (0x4208 if node == 5 else 0x4240), node
    # The bench's own brake check after the disable says so too (what the encoders saw).
    [check] = [e["message"] for e in log.channels["/events"] if e["name"] == "brake check"]
    moved = re.search(r"joints moved (\S+) rad, (\S+) rad, (\S+) m", check)
    assert moved and all(float(value) < 1e-3 for value in moved.groups()), check


def test_without_brakes_joint_6_falls_after_the_stop(tmp_path):
    # The same stop with no brake on any drive, as the bench was before: joint 6 sinks.
    log, _, drift = _stop(tmp_path, "unbraked", *NO_BRAKES)
    assert drift > 1e-2  # rad
    assert not any(w & 0x4000 for _, w in _words(log, 0x286))


def test_homing_method_37_references_joint_6_with_its_offset_and_moves_nothing(tmp_path):
    offset = 5000  # increments: 0.021 rad
    # Drive 6 with an incremental encoder (the emulated profile's default is absolute), which
    # the master references by homing on the current position.
    result, log = _run(
        tmp_path,
        "homed",
        "--set",
        f"joints.1.drive.profile.homing={{method: 37, offset_counts: {offset}}}",
        "--set",
        "emulator.drives.1.homing={method: 37}",
        duration=0.3,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    requests = [f["data"] for f in log.channels["/can/frames"] if f["id"] == 0x606]
    # After the boot's CST set-up: home offset, method, homing mode; CST again after homing.
    cst = "2f6060000a000000"  # 0x6060 = 10
    sequence = [
        cst,
        "237c600088130000",  # 0x607C = 5000
        "2f98600025000000",  # 0x6098 = 37
        "2f60600006000000",
    ]  # 0x6060 = 6, homing
    at = [requests.index(frame) for frame in sequence]
    assert at == sorted(at), at
    assert cst in requests[at[-1] :]
    assert "2f60600006000000" not in [
        f["data"] for f in log.channels["/can/frames"] if f["id"] in (0x605, 0x607)
    ]  # the others: absolute
    homing_start = next(t for t, w in _words(log, 0x206) if w == 0x1F)
    attained = next(t for t, w in _words(log, 0x286) if w & 0x1400 == 0x1400 and t >= homing_start)
    cst = next(t for t, w in _words(log, 0x286) if w == 0x1237 and t > attained)
    assert homing_start <= attained < cst
    # What joint 6's encoder reports is the truth plus the offset from homing on; the plant
    # itself is where it was (homing moves nothing), joint 5 not offset at all.
    truth = {m["t"]: m["q"] for m in log.channels["/plant/truth"]}
    positions = {
        node: [
            (f["t"], int.from_bytes(bytes.fromhex(f["data"])[:4], "little", signed=True))
            for f in log.channels["/can/frames"]
            if f["id"] == 0x180 + node
        ]
        for node in (5, 6)
    }
    after = [(t, p) for t, p in positions[6] if t > attained]
    assert len(after) > 100
    for t, position in after:
        assert abs(position - truth[t][1] * COUNTS_PER_RAD_6 - offset) <= 1, (t, position)
    before = [(t, p) for t, p in positions[6] if t < homing_start]
    assert before and all(abs(p - truth[t][1] * COUNTS_PER_RAD_6) <= 1 for t, p in before)
    assert abs(truth[attained][1]) < 1e-4  # rad: the joint was not moved to be homed
    assert all(abs(p - truth[t][0] * 4096 * 350.0 / (2.0 * math.pi)) <= 1 for t, p in positions[5])


def test_a_homing_method_the_drive_cannot_run_fails_the_boot_naming_it(tmp_path):
    result, log = _run(
        tmp_path, "unhomed", "--set", "joints.1.drive.profile.homing={method: 1}", duration=0.3
    )
    assert result.returncode == 1
    assert result.stdout.splitlines()[-1] == (
        "FAILED: boot of node 6 failed at 0x6098:00: homing error (method 1), statusword 0x2637"
    )
    # Drive 6 was asked to home (bit 4) and then, like every drive, disabled: no tracking.
    assert 0x1F in [w for _, w in _words(log, 0x206)]
    assert log.channels.get("/controller/state", []) == []
    for node in (5, 6, 7):
        assert _words(log, 0x280 + node)[-1][1] & 0x4F == 0x40  # switch on disabled
