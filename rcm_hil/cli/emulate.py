"""`rcm-hil emulate`: the three emulated drives and the RCM plant on a bus, until Ctrl-C.

Alone (`rcm-hil emulate --bus virtual --channel bench`) it joins the channel on the local
carrier, so python-can tools and a controller can join too (with `--endpoint`, on Zenoh).
Inside a run (`--run-id`, started by `rcm-hil run`) it connects to the run's Zenoh endpoint,
publishes `/plant/truth` (in batches) and declares its liveliness token.
"""

import argparse
import contextlib
import signal
from collections.abc import Callable
from pathlib import Path
from typing import Self

from bench_common.clock import CLOCK_MODES
from drivers.transport.can_port import open_port
from drivers.transport.faults import FaultPlan
from drivers.transport.virtual_bus import INTERFACE_NAME as VIRTUAL_INTERFACE
from drivers.transport.zenoh_session import open_session
from plant_emulator.runner import Emulator, StopFlag
from rcm_hil.cli.common import add_config_arguments, check_bus, check_run_id, load_config
from rcm_hil.cli.run import VIRTUAL
from rcm_hil.config.errors import ConfigError
from rcm_hil.config.faults import describe_faults, injected
from rcm_hil.drives.eds import export_eds_file
from rcm_hil.recording.topics import frames_sent
from rcm_hil.telemetry.emulator_hooks import FaultEvents, TruthPublisher
from rcm_hil.telemetry.liveliness import declare_alive, wait_alive
from rcm_hil.telemetry.messages import fault_injected
from rcm_hil.telemetry.publisher import TelemetryPublisher, telemetry_wait

RECORDER_WAIT_S = 10.0


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("emulate", help="emulated drives (nodes 5, 6, 7) and plant on a bus")
    add_config_arguments(parser)
    parser.add_argument(
        "--bus", default=VIRTUAL, help="'virtual' or a python-can interface (e.g. socketcan)"
    )
    parser.add_argument("--channel", help="CAN channel (default: the configuration's)")
    parser.add_argument("--clock", choices=CLOCK_MODES, help="default: the configuration's")
    parser.add_argument(
        "--endpoint",
        help="the run's Zenoh endpoint (with --run-id); alone: "
        "carry the virtual bus on Zenoh there",
    )
    parser.add_argument("--run-id", help="publish telemetry and liveliness for this run")
    parser.add_argument(
        "--export-eds",
        type=Path,
        metavar="DIR",
        help="write an EDS file per emulated drive into DIR and exit",
    )
    parser.set_defaults(handler=main)


class _BusFaults:
    """Arms the fault plan on the emulator's bus once it has answered its first SYNC: from
    bench time 0 on, as on the controller's side, so that the boot is never faulted; then,
    with telemetry, puts each fault as it fires in ``/events`` at its cycle's bench time."""

    def __init__(
        self, emulator: Emulator, plan: FaultPlan, telemetry: TelemetryPublisher | None
    ) -> None:
        self.emulator, self.plan, self.telemetry, self.armed = emulator, plan, telemetry, False

    def __call__(self) -> None:
        bus = self.emulator.port.bus
        if not self.armed:
            if self.emulator.clock == "lockstep":  # a delay counts cycles, as the run does
                bus.cycle_period = self.emulator.period
            bus.faults = self.plan
            self.armed = True
        if self.telemetry is not None:
            t = self.emulator.sampled_at
            for fault in bus.take_injected():
                self.telemetry.publish_event(
                    t, fault_injected(f"{fault.describe()}, drives → controller", t)
                )


class _ZenohLink:
    """The emulator's Zenoh side in a run: its session, telemetry and liveliness token, held
    until `close` (released in reverse), or cut for good on SIGUSR1 (the process fault
    ``disconnect``: a peer that vanishes while its process lives): its telemetry and its
    liveliness token go, its drives go on answering on CAN. The cut is a hook, so that it
    happens in the emulator's own thread, between two cycles."""

    def __init__(self, endpoint: str, run_id: str, clock: str) -> None:
        self._resources = contextlib.ExitStack()
        self.session = self._resources.enter_context(
            open_session(connect=[endpoint], mode="client", wait_before_drop=telemetry_wait(clock))
        )
        self.run_id = run_id
        self.telemetry: TelemetryPublisher | None = None
        self.emulator: Emulator | None = None
        self.hooks: list[Callable[[], None]] = []
        self.cut = StopFlag()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def start(self, emulator: Emulator, hooks: list[Callable[[], None]]) -> None:
        """Publish `emulator`'s telemetry once the recorder has subscribed (or after
        RECORDER_WAIT_S), then declare the emulator alive: the run's sign that it is ready.
        Adds its hooks to `hooks` (the emulator's ``on_sampled`` ones)."""
        telemetry = self.telemetry = self._resources.enter_context(
            TelemetryPublisher(self.session, self.run_id, [])
        )
        missing = telemetry.wait_subscribed(RECORDER_WAIT_S)
        if missing:
            print(
                f"emulator: the recorder did not subscribe to {', '.join(missing)} "
                f"within {RECORDER_WAIT_S:g} s",
                flush=True,
            )
        hooks.append(TruthPublisher(emulator, telemetry))
        emulator.on_fault = FaultEvents(telemetry)
        self._resources.enter_context(declare_alive(self.session, self.run_id, "emulator"))
        self.emulator, self.hooks = emulator, hooks
        signal.signal(signal.SIGUSR1, lambda *_: self.cut.set())
        hooks.insert(0, self)

    def __call__(self) -> None:
        if not self.cut.is_set() or self.session is None:
            return
        self.hooks[:] = [h for h in self.hooks if not isinstance(h, TruthPublisher | _ZenohLink)]
        for hook in self.hooks:
            if isinstance(hook, _BusFaults):
                hook.telemetry = None
        self.emulator.on_fault = None
        self.close()
        print(
            f"emulator: Zenoh link cut at bench time {self.emulator.sampled_at:.3f} s "
            f"(SIGUSR1): no more telemetry, the drives go on",
            flush=True,
        )

    def end(self, faults: dict[str, int] | None, frames: dict[str, int]) -> None:
        """The emulator's end-of-run message (what its bus injected and sent), unless the
        link was cut or its telemetry never started."""
        if self.telemetry is not None:
            emulator = self.emulator
            self.telemetry.publish_run_end(
                emulator.stats.syncs * emulator.period, "emulator", faults, frames
            )

    def close(self) -> None:
        """Undeclare the token and the telemetry, close the session (idempotent)."""
        self._resources.close()
        self.session = self.telemetry = None


def _call_all(hooks: list[Callable[[], None]]) -> Callable[[], None]:
    def call() -> None:
        for hook in tuple(hooks):  # a hook may take others out (the Zenoh link's cut)
            hook()

    return call


def main(args: argparse.Namespace) -> int:
    config = load_config(args)
    if args.export_eds is not None:
        for params in config.emulator.drives:
            print(f"node {params.node}: {export_eds_file(params, args.export_eds)}")
        return 0
    interface = VIRTUAL_INTERFACE if args.bus == VIRTUAL else args.bus
    channel = args.channel or config.bus.channel
    check_bus(interface, channel)
    if args.run_id:
        check_run_id(args.run_id)
        if not args.endpoint:
            raise ConfigError("--run-id", "", "needs --endpoint, the run's Zenoh endpoint")
    kwargs: dict[str, object] = {"bitrate": config.bus.bitrate}
    if interface == VIRTUAL_INTERFACE and args.endpoint and not args.run_id:
        # Alone with an endpoint: the bus rides on Zenoh (a bus that spans machines); in a
        # run, or alone without one, on the local carrier.
        kwargs |= {"endpoint": args.endpoint, "mode": "auto"}
    with contextlib.ExitStack() as resources:
        link = (
            resources.enter_context(
                _ZenohLink(args.endpoint, args.run_id, args.clock or config.clock.mode)
            )
            if args.run_id
            else None
        )
        stop = StopFlag()
        for signum in (signal.SIGINT, signal.SIGTERM):
            signal.signal(signum, lambda *_: stop.set())
        port = resources.enter_context(open_port(interface, channel, **kwargs))
        try:
            if link is not None:
                # The drives' power-on boot-up frames belong in the recording: wait for its ear.
                wait_alive(link.session, args.run_id, ["recorder"], timeout=RECORDER_WAIT_S)
            emulator = Emulator(
                port,
                config.emulator.drives,
                config.emulator.plant,
                args.clock or config.clock.mode,
                config.clock.period,
                config.faults.drive_faults(),
            )
            hooks: list[Callable[[], None]] = []
            if link is not None:
                link.start(emulator, hooks)
            if config.faults.active:  # the drives' side of the run's faults
                telemetry = link.telemetry if link is not None else None
                hooks.append(_BusFaults(emulator, config.faults.plan("drives"), telemetry))
            emulator.on_sampled = _call_all(hooks) if hooks else None
            print(
                f"emulator: nodes {[d.node for d in config.emulator.drives]} on {interface} "
                f"{channel!r}, {emulator.clock} clock; Ctrl-C stops",
                flush=True,
            )
            emulator.run(stop)
        finally:
            # The bus first (the stack then releases the Zenoh side): it must leave its channel
            # even when the run's Zenoh router is gone (a killed supervisor), where the
            # end-of-run message may fail; closed, it has counted every frame it sent.
            faults = injected(port) if config.faults.active else None
            port.close()
            if link is not None:
                link.end(faults, frames_sent(port.bus, channel))
    print(
        f"emulator: stopped after {emulator.stats.syncs} SYNCs"
        + (f"; faults injected: {describe_faults(faults)}" if faults is not None else ""),
        flush=True,
    )
    return 0
