"""The fault campaign: each file of configs/faults/ run in lockstep, its row of
docs/faults.md's reaction asserted from the run's raw /can/frames (which stop, how fast in SYNCs,
every reachable drive stopped, nothing enabled afterwards), not from the bench's own summary."""

import collections
import concurrent.futures
import itertools
import json
import math
import re
from pathlib import Path

import pytest
from mcap.reader import make_reader

from drivers.cia402.states import PowerState, decode_statusword
from rcm_hil.recording.reader import read_run
from tests.integration.bench_runs import golden_values, rcm_hil, state_values

pytestmark = pytest.mark.timeout(300)  # the first test waits for its run among all

CAMPAIGN = Path(__file__).resolve().parents[2] / "configs" / "faults"
NODES = (5, 6, 7)
PERIOD = 0.001
FAULT_AT = 0.3  # s: when the campaign's drive faults start
MISSING_LIMIT = 20  # safety.max_consecutive_missing
HEARTBEAT_TIMEOUT = 0.3  # s: the master's consumer time for a drive
WINDOW_6, TIMEOUT = 0.15, 0.05  # joint 6's following-error window (rad) and 0x6066 (s)
DEMAND_EVERY = 10  # cycles between two position demands of a drive
STOPPED = (
    PowerState.QUICK_STOP_ACTIVE,
    PowerState.SWITCH_ON_DISABLED,
    PowerState.FAULT_REACTION_ACTIVE,
    PowerState.FAULT,
)


# Runs other than 1 s in lockstep: (clock, duration s). A stall shows only in realtime (in
# lockstep bench time waits for it); a lost recorder is noticed in wall time, which a 1 s
# lockstep run (0.4 s of wall time) may not last; a pause is compared with the 5 s golden run.
RUNS = {
    "controller_stall": ("realtime", 2),
    "recorder_killed": ("lockstep", 10),
    "recorder_interrupted": ("lockstep", 10),
    "emulator_paused": ("lockstep", 5),
    "emulator_killed": ("lockstep", 10),
    "motor_overheat": ("lockstep", 2),
    "recorder_paused": ("lockstep", 5),
    "emulator_disconnected": ("lockstep", 10),
}
# Settings a campaign file needs beyond its faults (said in the file).
THERMAL_TAU = 0.2  # s: joint 6's motor for motor_overheat
SETTINGS = {
    "motor_overheat": [
        "safety.tau_max=[200,200,300]",
        "safety.tracking_error_max=[2,2,0.1]",
        "joints.1.following_error=1.5",
        f"emulator.drives.1.thermal_time_constant_s={THERMAL_TAU}",
    ]
}


class Run:
    """One campaign file's run, lockstep unless RUNS says otherwise: exit status, verdict and
    the raw frames."""

    def __init__(self, name: str, tmp_path: Path) -> None:
        out = self.out = tmp_path / f"{name}.mcap"
        clock, duration = RUNS.get(name, ("lockstep", 1))
        settings = [arg for setting in SETTINGS.get(name, []) for arg in ("--set", setting)]
        self.result = rcm_hil(
            "run",
            "--bus",
            "virtual",
            "--clock",
            clock,
            "--duration",
            str(duration),
            "--faults",
            name,
            *settings,
            "--out",
            str(out),
        )
        assert "Traceback" not in self.result.stderr, self.result.stderr
        self.verdict = self.result.stdout.splitlines()[-1]
        self.log = log = read_run(out)
        self.frames = log.channels.get("/can/frames", [])
        self.events = log.channels.get("/events", [])

    def words(self, can_id: int) -> list[tuple[float, int]]:
        """(bench time, first u16) of every frame of ``can_id``: statusword, controlword,
        EMCY code."""
        return [
            (f["t"], int.from_bytes(bytes.fromhex(f["data"])[:2], "little"))
            for f in self.frames
            if f["id"] == can_id and not f["error"]
        ]

    def first_quick_stop(self) -> float:
        """Bench time of the first controlword that asks for quick stop (bit 2 low) after
        operation enabled was commanded, on any drive."""
        times = []
        for node in NODES:
            words = self.words(0x200 + node)
            enabled = next(i for i, (_, cw) in enumerate(words) if cw & 0x0F == 0x0F)
            times += [t for t, cw in words[enabled:] if cw & 0x04 == 0]
        return min(times)

    def assert_stopped(self, nodes=NODES) -> float:
        """Every drive of ``nodes`` shows a stop after the quick stop was asked for and is
        never asked to enable again; the stop's bench time."""
        stop = self.first_quick_stop()
        for node in nodes:
            after = [decode_statusword(sw) for t, sw in self.words(0x280 + node) if t >= stop]
            assert after and after[-1] in STOPPED, (node, after[-3:])
            assert PowerState.OPERATION_ENABLED not in after[1:], node
            enables = [t for t, cw in self.words(0x200 + node) if t > stop and cw & 0x0F == 0x0F]
            assert enables == [], (node, enables[:3])
        return stop

    def last_frame_of(self, can_id: int) -> float:
        return max(f["t"] for f in self.frames if f["id"] == can_id)


def test_every_campaign_file_has_a_test():
    assert {p.stem for p in CAMPAIGN.glob("*.yaml")} == set(CHECKS)


def check_node_silent(run: Run) -> None:
    assert run.result.returncode == 1 and "node 6" in run.verdict, run.verdict
    sent_by_node_6 = {0x086, 0x186, 0x286, 0x586, 0x706}  # EMCY, TPDO1/2, SDO, heartbeat
    from_node_6 = [f for f in run.frames if f["id"] in sent_by_node_6 and f["t"] > FAULT_AT]
    assert from_node_6 == []  # nothing from node 6 after its silence began
    stop = run.assert_stopped(nodes=(5, 7))
    assert stop - FAULT_AT <= HEARTBEAT_TIMEOUT + 2 * PERIOD  # within the heartbeat budget
    assert any(
        e["name"] == "fault injected" and "silent on node 6" in e["message"] for e in run.events
    )


def check_emcy(node: int, code: int):
    def check(run: Run) -> None:
        assert run.result.returncode == 1 and "EMCY" in run.verdict, run.verdict
        [(t, seen)] = [(t, c) for t, c in run.words(0x080 + node) if c]
        assert seen == code and abs(t - FAULT_AT) <= PERIOD
        drive = [decode_statusword(sw) for ts, sw in run.words(0x280 + node) if ts >= t]
        assert PowerState.FAULT in drive or PowerState.FAULT_REACTION_ACTIVE in drive
        stop = run.assert_stopped(nodes=tuple(n for n in NODES if n != node))
        assert stop - t <= 3 * PERIOD  # the EMCY's cycle or the next

    return check


def check_following_error(run: Run) -> None:
    assert run.result.returncode == 1 and "0x8611" in run.verdict, run.verdict
    [(t, code)] = [(t, c) for t, c in run.words(0x086) if c]
    assert code == 0x8611
    # The drive checks the demand of every 10th cycle against its window (0.15 rad) and
    # faults once the error has been past it for 0x6066 = 50 ms.
    states = read_run(run.out).channels["/controller/state"]
    past = min(s["t"] for s in states if abs(s["e"][1]) > WINDOW_6)
    assert past + TIMEOUT <= t + PERIOD <= past + TIMEOUT + DEMAND_EVERY * PERIOD + PERIOD
    drive = [decode_statusword(sw) for ts, sw in run.words(0x286) if ts >= t]
    assert PowerState.FAULT in drive or PowerState.FAULT_REACTION_ACTIVE in drive
    stop = run.assert_stopped(nodes=(5, 7))
    assert stop - t <= 3 * PERIOD


def check_encoder_frozen(run: Run) -> None:
    assert run.result.returncode == 1 and "node 5" in run.verdict and "0x8611" in run.verdict
    frozen = {f["data"][:8] for f in run.frames if f["id"] == 0x185 and f["t"] >= FAULT_AT}
    assert len(frozen) == 1  # position actual never changes again
    [(t, code)] = [(t, c) for t, c in run.words(0x085) if c]
    assert code == 0x8611 and t > FAULT_AT + TIMEOUT
    stop = run.assert_stopped(nodes=(6, 7))
    assert stop - t <= 3 * PERIOD


def check_encoder_spike(run: Run) -> None:
    assert run.result.returncode == 1 and "following error: joint 5" in run.verdict, run.verdict
    positions = [
        (f["t"], int.from_bytes(bytes.fromhex(f["data"])[:4], "little", signed=True))
        for f in run.frames
        if f["id"] == 0x185
    ]
    jumps = [t for (_, p), (t, q) in itertools.pairwise(positions) if abs(q - p) > 50_000]
    assert jumps and abs(jumps[0] - FAULT_AT) < PERIOD / 2  # the glitch, at 0.3 s
    stop = run.assert_stopped()
    assert stop - FAULT_AT <= 2 * PERIOD  # the glitch's cycle or the next


def check_controller_stall(run: Run) -> None:
    assert run.result.returncode == 1 and "0x8250" in run.verdict, run.verdict
    for node in NODES:  # every drive's RPDO timeout, latched: in fault to the end, never
        [(t, _)] = [(t, c) for t, c in run.words(0x080 + node) if c]  # re-enabled
        # in realtime the stalled loop sends no SYNC: bench time, which counts them, stands
        after = [decode_statusword(sw) for ts, sw in run.words(0x280 + node) if ts >= t]
        assert after and after[-1] is PowerState.FAULT, (node, after[-3:])
        assert PowerState.OPERATION_ENABLED not in after[after.index(PowerState.FAULT) :], node
        assert [ts for ts, cw in run.words(0x200 + node) if ts > t and cw == 0x0F] == []
        assert t >= 0.5  # in the stall
    assert any(e["message"].startswith("stall of the controller for 0.3 s") for e in run.events)


def check_recorder_killed(run: Run) -> None:
    # Noticed in wall time: a protective stop naming the recorder, or, when the lockstep run
    # was done first, a failed run that names it all the same
    assert run.result.returncode == 1 and "recorder" in run.verdict, run.verdict
    assert not run.log.complete and run.log.loss  # a prefix, recovered, and said so
    # Up to its last complete chunk: a prefix of the run, without a gap (on a busy machine
    # the prefix may be short: the recorder runs at a lower priority).
    states = run.log.channels.get("/controller/state", [])
    assert [s["seq"] for s in states] == list(range(len(states))) and len(states) < 10_000


def check_recorder_interrupted(run: Run) -> None:
    # the run stops naming the recorder, or, done first, says its recording ended early
    assert run.result.returncode == 1 and (
        "the recorder process disappeared" in run.verdict
        or "the recorder ended its file at bench time" in run.verdict
    ), run.verdict
    with run.out.open("rb") as f:
        summary = make_reader(f).get_summary()  # the file ends with a valid summary …
    assert summary is not None
    counts = summary.statistics.channel_message_counts
    for channel_id, channel in summary.channels.items():  # … whose counts are its messages
        assert counts.get(channel_id, 0) == len(run.log.channels.get(channel.topic, [])), (
            channel.topic
        )
    states = run.log.channels["/controller/state"]
    assert [s["seq"] for s in states] == list(range(len(states)))  # none lost before the end


def check_emulator_paused(run: Run) -> None:
    assert run.result.returncode == 0 and run.verdict == "completed 5,000 cycles, no faults"
    assert state_values(run.out) == golden_values()  # lockstep: the same values as unpaused


def check_recorder_paused(run: Run) -> None:
    assert run.result.returncode == 1 and "RECORDING INCOMPLETE" in run.verdict, run.verdict
    assert state_values(run.out) == golden_values()  # nobody waited on the recorder
    # What the controller's bus sent, less what it dropped for the stalled recorder (counted),
    # is what the file holds of its frames: a loss counted on both sides, frame for frame.
    counted = re.search(
        r"this node sent (\d+) frames.*undelivered to stalled members (\d+)", run.result.stdout
    )
    sent, undelivered = int(counted[1]), int(counted[2])
    frames_by_sender = collections.Counter(f["sender"] for f in run.frames)
    assert undelivered > 0 and sent - undelivered in frames_by_sender.values(), (
        sent,
        undelivered,
        frames_by_sender,
    )
    streams = json.loads(run.log.metadata["recorder.loss"]["streams"])
    lost = {}
    for name, count in streams.items():
        if name.startswith("/can/frames/"):  # one stream per sender on the bus
            assert count["received"] == frames_by_sender[int(name.rpartition("/")[2])], name
            lost[count["received"]] = count["lost"]
    # the recorder's count of the loss, gaps and tail (the end-of-run record says how many
    # frames the controller's bus sent), is the bus's count, frame for frame
    assert lost[sent - undelivered] == undelivered


def check_emulator_disconnected(run: Run) -> None:
    assert run.result.returncode == 1 and run.verdict.startswith(
        "completed 10,000 cycles, no faults; RECORDING INCOMPLETE: the emulator's telemetry "
        "stops at 0.5"
    ), run.verdict
    truth = run.log.channels["/plant/truth"]
    # The gap: nothing after the cut, which comes as the controller passes 0.5 s; the
    # emulator, a cycle ahead or behind, may or may not have published that cycle's sample.
    assert 0.5 - 2 * PERIOD < truth[-1]["t"] < 0.5 + 2 * PERIOD
    assert [s["t"] for s in truth] == [k * PERIOD for k in range(len(truth))]  # … none before
    tpdo = [f["t"] for f in run.frames if f["id"] == 0x185]
    assert max(tpdo) > 9.9  # the drives answered to the end, on CAN
    assert len(run.log.channels["/controller/state"]) == 10_000
    [lost] = [e for e in run.events if e["name"] == "link lost"]
    assert "emulator's Zenoh link was lost" in lost["message"]


def check_emulator_killed(run: Run) -> None:
    assert run.result.returncode == 1 and "the emulator process disappeared" in run.verdict
    drives = {0x80 + n for n in NODES} | {0x180 + n for n in NODES} | {0x280 + n for n in NODES}
    last = max(f["t"] for f in run.frames if f["id"] in drives)
    # Nothing from the drives once it was killed, as the controller passed 0.5 s. A bus
    # member sends to each other member in turn: killed between two sends, its last answer
    # reached the controller but not the recorder.
    assert 0.5 - 2 * PERIOD < last < 0.5 + 2 * PERIOD
    enables = [t for n in NODES for t, cw in run.words(0x200 + n) if t > last and cw == 0x0F]
    assert enables[:1] == [] or max(enables) < run.first_quick_stop()  # stop asked for


def check_motor_overheat(run: Run) -> None:
    assert run.result.returncode == 1 and "0x4210" in run.verdict, run.verdict
    [(t, code)] = [(t, c) for t, c in run.words(0x086) if c]
    assert code == 0x4210
    # The I²t model run over the torque actual drive 6 reported (TPDO2, ‰ of rated), each
    # value held until the next: the load passes 1 where the drive faulted.
    reported = sorted(
        (f["t"], int.from_bytes(bytes.fromhex(f["data"])[2:4], "little", signed=True))
        for f in run.frames
        if f["id"] == 0x286
    )
    load, torque, crossed, index = 0.0, 0, None, 0
    for cycle in range(round(t / PERIOD) + 10):
        while index < len(reported) and reported[index][0] <= cycle * PERIOD + PERIOD / 2:
            torque = reported[index][1]
            index += 1
        heat = (torque / 1000) ** 2
        load = heat + (load - heat) * math.exp(-PERIOD / THERMAL_TAU)
        if load > 1.0:
            crossed = cycle * PERIOD
            break
    assert crossed is not None and abs(crossed - t) <= 2 * PERIOD, (crossed, t)
    stop = run.assert_stopped(nodes=(5, 7))
    assert stop - t <= 3 * PERIOD


def nothing_enabled(run: Run) -> None:
    for node in NODES:
        assert [cw for _, cw in run.words(0x200 + node) if cw & 0x0F == 0x0F] == [], node


def check_drive_never_boots(run: Run) -> None:
    assert run.result.returncode == 1, run.verdict
    assert run.verdict == "FAILED: boot of node 6 failed: no boot-up within 2 s"
    sent_by_node_6 = {0x086, 0x186, 0x286, 0x586, 0x706}  # EMCY, TPDO1/2, SDO, boot-up
    assert [f for f in run.frames if f["id"] in sent_by_node_6] == []
    nothing_enabled(run)


def check_sdo_timeout(run: Run) -> None:
    assert run.result.returncode == 1 and "boot of node 6 failed at 0x1000:00" in run.verdict
    assert "SDO protocol timed out" in run.verdict
    requests = [f for f in run.frames if f["id"] == 0x606]
    assert requests and not [f for f in run.frames if f["id"] == 0x586]  # asked, never answered
    assert any(f["id"] == 0x706 and f["data"] == "00" for f in run.frames)  # it did boot
    nothing_enabled(run)


def check_wrong_dlc(run: Run) -> None:
    assert run.result.returncode == 1 and "0x8210" in run.verdict, run.verdict
    short = [(f["t"], f["dlc"]) for f in run.frames if f["id"] == 0x186 and f["dlc"] != 8]
    assert [dlc for _, dlc in short] == [7] * 5
    counted = [e["t"] for e in run.events if e["name"] == "BadFrame" and "0x186" in e["message"]]
    assert counted == [t for t, _ in short]  # each counted and recorded, in its cycle
    [(t_rpdo, dlc)] = [(f["t"], f["dlc"]) for f in run.frames if f["id"] == 0x206 and f["dlc"] != 4]
    [(t_emcy, code)] = [(t, c) for t, c in run.words(0x086) if c]
    assert dlc == 2 and code == 0x8210 and t_emcy == t_rpdo  # answered in the same cycle
    assert run.first_quick_stop() > short[-1][0]  # no stop for the short TPDOs
    stop = run.assert_stopped()
    assert stop - t_emcy <= 3 * PERIOD


def check_operator_stop(run: Run) -> None:
    assert run.result.returncode == 1 and run.verdict == (
        "PROTECTIVE STOP at 0.500 s: operator stop: SIGINT"
    )
    stop = run.assert_stopped()
    assert 0.5 <= stop <= 0.5 + 2 * PERIOD


def check_bus_off(run: Run) -> None:
    assert run.result.returncode == 1 and "bus-off" in run.verdict, run.verdict
    run.assert_stopped()


def check_drops(run: Run) -> None:
    assert run.result.returncode == 0, run.result.stdout
    assert run.verdict == "completed 1,000 cycles, no faults"
    dropped = collections.Counter()  # (direction, COB-ID) → drops in /events
    for (direction, can_id, _), n in injected_faults(run, "drop").items():
        dropped[direction, can_id] += n
    assert sum(dropped.values()) == sum(e["name"] == "fault injected" for e in run.events)
    for direction in ("controller → drives", "drives → controller"):
        line = next(
            li
            for li in run.result.stdout.splitlines()
            if f"faults injected {direction}: drop" in li
        )
        reported = int(line.rpartition(" ")[2])
        assert reported > 0 and reported == sum(
            n for (side, _), n in dropped.items() if side == direction
        ), line
    # Frames sent once a cycle: those missing from the wire are exactly the drops recorded.
    seen = collections.Counter(f["id"] for f in run.frames if not f["error"])
    cycles = round(max(f["t"] for f in run.frames) / PERIOD) + 1
    for can_id in (0x080, *(0x200 + n for n in NODES)):  # SYNC, RPDO1: every cycle
        assert cycles - seen[can_id] == dropped["controller → drives", can_id], hex(can_id)
    for can_id in (0x180 + n for n in NODES):  # TPDO1: every SYNC on the wire
        assert seen[0x080] - seen[can_id] == dropped["drives → controller", can_id], can_id
    quick_stops = [
        t for n in NODES for t, cw in run.words(0x200 + n) if cw & 0x0F == 0x0B
    ]  # an enabled drive asked to quick stop
    assert quick_stops == []


def injected_faults(run: Run, kind: str) -> collections.Counter:
    """(direction, COB-ID, cycle) → faults of ``kind`` that ``/events`` records."""
    fired = collections.Counter()
    for event in run.events:
        what = (
            re.fullmatch(
                rf"{kind} of frame 0x(\w+), (.+) at bench time ([0-9.]+) s", event["message"]
            )
            if event["name"] == "fault injected"
            else None
        )
        if what:
            fired[what[2], int(what[1], 16), round(float(what[3]) / PERIOD)] += 1
    return fired


def check_delays(run: Run) -> None:
    assert run.result.returncode == 0 and run.verdict == "completed 1,000 cycles, no faults"
    delayed = injected_faults(run, "delay")
    for direction in ("controller → drives", "drives → controller"):
        line = next(
            li
            for li in run.result.stdout.splitlines()
            if f"faults injected {direction}: delay" in li
        )
        assert (
            int(line.rpartition(" ")[2])
            == sum(n for (side, _, _), n in delayed.items() if side == direction)
            > 10
        ), line
    times = [f["t"] for f in run.frames]
    assert times == sorted(times)  # no time reversal in the log
    # Each delayed frame is missing from its cycle and arrives two cycles (2 ms) later, in
    # bench time: the frames per cycle the wire shows are exactly what that predicts.
    seen = collections.Counter((f["id"], round(f["t"] / PERIOD)) for f in run.frames)
    last = max(cycle for _, cycle in seen)

    def predicted(direction: str, can_id: int, sent: int, cycle: int) -> int:
        return sent - delayed[direction, can_id, cycle] + delayed[direction, can_id, cycle - 2]

    for can_id in (0x080, *(0x200 + n for n in NODES)):  # the master's, every cycle
        for cycle in range(5, last + 1):
            assert seen[can_id, cycle] == predicted("controller → drives", can_id, 1, cycle), (
                hex(can_id),
                cycle,
            )
    for can_id in (0x180 + n for n in NODES):  # the drives answer each cycle with a SYNC
        for cycle in range(5, last + 1):
            answered = 1 if seen[0x080, cycle] else 0
            assert seen[can_id, cycle] == predicted(
                "drives → controller", can_id, answered, cycle
            ), (hex(can_id), cycle)


def check_missing(node: int, cause: str):
    def check(run: Run) -> None:
        assert run.result.returncode == 1 and cause in run.verdict, run.verdict
        assert f"node {node}" in run.verdict
        stop = run.assert_stopped(nodes=tuple(n for n in NODES if n != node))
        last = run.last_frame_of(0x180 + node)
        assert stop - last <= (MISSING_LIMIT + 2) * PERIOD, (stop, last)

    return check


def check_drive_reboot(run: Run) -> None:
    assert run.result.returncode == 1 and "rebooted" in run.verdict, run.verdict
    [boot] = [f for f in run.frames if f["id"] == 0x705 and f["data"] == "00" and f["t"] > 0.0]
    assert abs(boot["t"] - FAULT_AT) <= PERIOD
    run.assert_stopped(nodes=(6, 7))
    enables = [t for t, cw in run.words(0x205) if t > boot["t"] and cw & 0x0F == 0x0F]
    assert enables == []  # never re-enabled


def check_error_frames(run: Run) -> None:
    assert run.result.returncode == 0 and run.verdict == "completed 1,000 cycles, no faults"
    errors = [f for f in run.frames if f["error"]]
    assert len(errors) > 5  # recorded as every node saw them


CHECKS = {
    "node_silent": check_node_silent,
    "emcy_over_current": check_emcy(5, 0x2310),
    "emcy_over_temperature": check_emcy(7, 0x4210),
    "bus_off": check_bus_off,
    "drops": check_drops,
    "delays": check_delays,
    "tpdo_lost": check_missing(6, "TPDO missing"),
    "sync_lost": check_missing(7, "TPDO missing"),
    "drive_reboot": check_drive_reboot,
    "following_error": check_following_error,
    "encoder_frozen": check_encoder_frozen,
    "encoder_spike": check_encoder_spike,
    "controller_stall": check_controller_stall,
    "recorder_killed": check_recorder_killed,
    "recorder_interrupted": check_recorder_interrupted,
    "emulator_paused": check_emulator_paused,
    "emulator_killed": check_emulator_killed,
    "motor_overheat": check_motor_overheat,
    "drive_never_boots": check_drive_never_boots,
    "sdo_timeout": check_sdo_timeout,
    "wrong_dlc": check_wrong_dlc,
    "operator_stop": check_operator_stop,
    "recorder_paused": check_recorder_paused,
    "emulator_disconnected": check_emulator_disconnected,
    "error_frames": check_error_frames,
}


@pytest.fixture(scope="module")
def campaign(request, tmp_path_factory):
    """The selected lockstep campaign runs, two at a time (each run is processes waiting on
    each other's cycles: two keep a 2-core machine busier than one); the realtime one is run
    alone by its test, as a realtime run's timing is its subject."""
    selected = {
        item.callspec.params["name"]
        for item in request.session.items
        if item.originalname == "test_campaign_file_gives_its_rows_reaction"
    }
    folder = tmp_path_factory.mktemp("campaign")
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        yield {
            name: pool.submit(Run, name, folder)
            for name in sorted(selected)
            if RUNS.get(name, ("lockstep",))[0] == "lockstep"
        }


@pytest.mark.parametrize("name", sorted(CHECKS))
def test_campaign_file_gives_its_rows_reaction(name, campaign, tmp_path):
    run = campaign[name].result() if name in campaign else Run(name, tmp_path)
    if name not in ("recorder_killed", "recorder_interrupted", "recorder_paused"):  # lossy
        assert run.log.complete
    CHECKS[name](run)
