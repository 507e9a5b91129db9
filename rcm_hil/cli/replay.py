"""`rcm-hil replay LOG`: a recording back onto Zenoh (for a live tool or a second recorder) or
its master frames back onto a CAN bus (`--to-bus`, an open-loop test)."""

import argparse
import math
import signal
import time
from pathlib import Path

from drivers.transport.can_port import open_port
from drivers.transport.hardware import VIRTUAL_INTERFACE, is_hardware
from drivers.transport.zenoh_session import endpoint_problem, open_session
from rcm_hil.cli.common import check_bus, check_run_id, number
from rcm_hil.config.errors import ConfigError
from rcm_hil.hardware.commissioning import refuse_hardware
from rcm_hil.recording.errors import RecordingError
from rcm_hil.replay.bus_player import BusPlayer, master_frames
from rcm_hil.replay.errors import ReplayError
from rcm_hil.replay.pacing import Pacer
from rcm_hil.replay.schedule import build_schedule
from rcm_hil.replay.source import Recording, read_recording
from rcm_hil.replay.zenoh_replay import ZenohReplay
from rcm_hil.telemetry import keys

#: The target torque a replay onto hardware holds every RPDO1 to by default, ‰ of rated.
SAFE_TORQUE_PERMILLE = 100
SUBSCRIBER_WAIT_S = 30.0
MARKER_TIMEOUT_S = 5.0  # as clock.lockstep_timeout: a hang check only
_NS_PER_S = 1_000_000_000


def _topic(text: str) -> str:
    if not text.startswith("/") or text.endswith("/") or " " in text:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a topic name (e.g. {keys.CONTROLLER_STATE.channel})"
        )
    return text


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser(
        "replay", help="republish a recording on Zenoh, or its master frames on a CAN bus"
    )
    parser.add_argument("log", type=Path, help="the recording (MCAP) to replay")
    parser.add_argument(
        "--rate",
        type=number(),
        default=1.0,
        help="timeline speed: 1 as recorded, 2 twice as fast, 0 as fast as "
        "possible (--to-bus in lockstep: the emulator's answers pace it)",
    )
    parser.add_argument(
        "--loop",
        action="store_true",
        help="start again at the end, until Ctrl-C (Zenoh only: for live "
        "tools, a recorder would get every message once per pass)",
    )
    parser.add_argument(
        "--topics",
        nargs="+",
        type=_topic,
        metavar="TOPIC",
        help="replay only these topics (default: all)",
    )
    parser.add_argument(
        "--start",
        type=number(what="≥ 0 s of bench time"),
        default=0.0,
        metavar="S",
        help="from this bench time, s",
    )
    parser.add_argument(
        "--end",
        type=number(what="≥ 0 s of bench time"),
        default=math.inf,
        metavar="S",
        help="to this bench time, s",
    )
    parser.add_argument(
        "--endpoint",
        help="Zenoh endpoint to replay on, e.g. unixsock-stream/PATH (a recorder listening there)",
    )
    parser.add_argument(
        "--listen",
        action="store_true",
        help="listen on the endpoint (router) instead of connecting to it",
    )
    parser.add_argument("--run-id", help="replay as this run id (default: the recording's)")
    parser.add_argument(
        "--wait",
        type=number(what="≥ 0 s"),
        default=SUBSCRIBER_WAIT_S,
        metavar="S",
        help="longest wait for a subscriber before the first message, s",
    )
    parser.add_argument(
        "--to-bus",
        metavar="INTERFACE",
        help="put the master's frames on this python-can bus instead: "
        "rcm_virtual (the bench's), or hardware with --allow-hardware",
    )
    parser.add_argument("--channel", help="its channel (with --to-bus)")
    parser.add_argument(
        "--allow-hardware",
        action="store_true",
        help="allow --to-bus on an interface other than rcm_virtual (which "
        "may reach real drives); RPDO1 torques are then limited",
    )
    parser.add_argument(
        "--max-torque-permille",
        type=number(int, "0 … 1000 ‰"),
        metavar="PERMILLE",
        help=f"hold every RPDO1 target torque to ± this, ‰ of rated torque "
        f"(default on hardware {SAFE_TORQUE_PERMILLE}; on rcm_virtual: "
        f"not held)",
    )
    parser.set_defaults(handler=main)


class _Stop:
    """Ctrl-C or SIGTERM noted by the handler (installed while in the ``with``), looked at
    between sends."""

    def __init__(self) -> None:
        self.signalled = False
        self._previous: dict[int, object] = {}

    def __enter__(self) -> "_Stop":
        for signum in (signal.SIGINT, signal.SIGTERM):
            self._previous[signum] = signal.signal(signum, self._note)
        return self

    def __exit__(self, *_: object) -> None:
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)

    def _note(self, *_: object) -> None:
        self.signalled = True

    def __call__(self) -> bool:
        return self.signalled


def _check_options(args: argparse.Namespace) -> None:
    """Every option alone and together, before anything is read or opened."""
    if args.start > args.end:
        raise ConfigError("--start", "", f"{args.start:g} s is after --end {args.end:g} s")
    if args.max_torque_permille is not None and args.max_torque_permille > 1000:
        raise ConfigError(
            "--max-torque-permille",
            "",
            f"{args.max_torque_permille} ‰ is above the rated torque (1000 ‰): not a safe limit",
        )
    if args.run_id is not None:
        check_run_id(args.run_id)
    if args.to_bus is None:
        for given, option in (
            (args.channel, "--channel"),
            (args.allow_hardware or None, "--allow-hardware"),
            (args.max_torque_permille, "--max-torque-permille"),
        ):
            if given is not None:
                raise ConfigError(option, "", "needs --to-bus")
        if args.endpoint is None:
            raise ConfigError(
                "--endpoint",
                "",
                "needed: a Zenoh replay goes to an endpoint (or give --to-bus for a CAN bus)",
            )
        if (problem := endpoint_problem(args.endpoint)) is not None:
            raise ConfigError("--endpoint", "", problem)
        return
    for given, option in (
        (args.endpoint, "--endpoint"),
        (args.listen or None, "--listen"),
        (args.run_id, "--run-id"),
        (args.loop or None, "--loop"),
    ):
        if given is not None:
            raise ConfigError(option, "", "only for a Zenoh replay, not with --to-bus")
    check_bus(args.to_bus, args.channel, ("--to-bus", "--channel"))
    refuse_hardware(
        args.to_bus,
        args.channel,
        args.allow_hardware,
        "replay the master's frames on it, every RPDO1 torque held to --max-torque-permille",
        where=("--to-bus", ""),
    )


def _read(args: argparse.Namespace) -> Recording:
    if args.log.is_dir():
        raise RecordingError(str(args.log), "is a directory, not a recording")
    recording = read_recording(args.log)
    topics = recording.topics
    unknown = [t for t in args.topics or () if t not in topics]
    if unknown:
        raise ConfigError(
            "--topics",
            "",
            f"{', '.join(unknown)}: not in {args.log} (it holds "
            f"{', '.join(topics) or 'no messages'})",
        )
    if recording.loss is not None:
        print(f"replay: {args.log} is cut or damaged; replaying what it holds", flush=True)
    return recording


def main(args: argparse.Namespace) -> int:
    _check_options(args)
    recording = _read(args)
    with _Stop() as stop:
        if args.to_bus is not None:
            return _to_bus(args, recording, stop)
        return _to_zenoh(args, recording, stop)


def _to_zenoh(args: argparse.Namespace, recording: Recording, stop: _Stop) -> int:
    topics = frozenset(args.topics) if args.topics else None
    if (
        recording.period is None
        and (topics is None or keys.CAN.channel in topics)
        and keys.CAN.channel in recording.topics
    ):
        raise RecordingError(
            recording.path,
            f"its metadata gives no control period: the "
            f"cycles of its {keys.CAN.channel} cannot be replayed (leave them out "
            f"with --topics)",
        )
    schedule = build_schedule(
        recording.messages,
        recording.start_ns,
        period=recording.period,
        topics=topics,
        start=args.start,
        end=args.end,
    )
    run_id = args.run_id or recording.run_id
    with (
        open_session(listen=[args.endpoint], mode="router")
        if args.listen
        else open_session(connect=[args.endpoint], mode="client")
    ) as session:
        replay = ZenohReplay(session, run_id, recording, schedule)
        print(
            f"replay of {args.log} as run {run_id} on {args.endpoint}: "
            f"{schedule.messages} messages in {len(schedule.sends)} sends over "
            f"{schedule.duration / _NS_PER_S:.3f} s of bench time at rate {args.rate:g}; "
            f"waiting for a subscriber",
            flush=True,
        )
        try:
            replay.wait_subscribed(args.wait)
        except ReplayError as exc:
            replay.close(0.0)
            print(f"replay: {exc}", flush=True)
            return 1
        replay.publish_metadata()
        started = time.monotonic()
        passes = 0
        while True:
            pacer = Pacer(time.monotonic_ns(), args.rate, stopped=stop)
            made = replay.play(pacer, stop)
            passes += made == len(schedule.sends)
            if stop() or not args.loop:
                break
        roles = replay.publish_ends(args.start + schedule.duration / _NS_PER_S)
        wall = time.monotonic() - started
        finished = replay.close()
    print(
        f"replayed {passes} pass{'es' if passes != 1 else ''} in {wall:.3f} s"
        f"{' (stopped)' if stop() else ''}; end-of-run records: "
        f"{', '.join(roles) or 'none (the recording has none)'}"
        f"{'' if finished else '; a recorder was still there at the end'}",
        flush=True,
    )
    return 0


def _to_bus(args: argparse.Namespace, recording: Recording, stop: _Stop) -> int:
    try:
        frames = master_frames(recording.messages, args.start, args.end)
    except ValueError as exc:
        raise RecordingError(recording.path, str(exc)) from None
    hardware = is_hardware(args.to_bus)
    limit = args.max_torque_permille
    if limit is None and hardware:
        limit = SAFE_TORQUE_PERMILLE
    lockstep = args.to_bus == VIRTUAL_INTERFACE and recording.clock == "lockstep"
    with open_port(args.to_bus, args.channel) as port:
        player = BusPlayer(
            port, lockstep=lockstep, torque_limit=limit, marker_timeout=MARKER_TIMEOUT_S
        )
        started = time.monotonic()
        try:
            report = player.play(
                frames.bursts, Pacer(time.monotonic_ns(), args.rate, stopped=stop), stop
            )
        except ReplayError as exc:
            print(f"replay: {exc}", flush=True)
            return 1
        wall = time.monotonic() - started
    held = "" if limit is None else f"; {report.clamped} RPDO1 torques held to ±{limit} ‰"
    skipped = f"; {frames.skipped} non-data frames left out" if frames.skipped else ""
    print(
        f"replayed {report.frames} master frames in {report.bursts} bursts "
        f"({report.cycles} cycles, {'lockstep' if lockstep else 'timed'}) onto "
        f"{args.to_bus} {args.channel!r} in {wall:.3f} s{held}{skipped}"
        f"{' (stopped)' if not report.finished else ''}",
        flush=True,
    )
    return 0
