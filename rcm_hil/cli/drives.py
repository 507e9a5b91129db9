"""`rcm-hil drives`: look at and maintain the drives on a bus (the emulator's or real ones).

scan, status, identify and sdo-read only read; sdo-write, fault-reset and nmt change a drive and
need --allow-hardware on any interface but the bench's virtual bus. check-profile needs no bus.
The work is rcm_hil.drives'; this module parses, refuses and prints (plain or --json).
"""

import argparse
import json
import sys
from collections.abc import Callable, Iterator
from contextlib import ExitStack, contextmanager
from pathlib import Path

from drivers.master.errors import SdoError
from drivers.master.profile import DriveProfile
from drivers.transport.local_carrier import ChannelError, MasterLock
from drivers.transport.virtual_bus import INTERFACE_NAME as VIRTUAL_INTERFACE
from rcm_hil.cli.common import add_config_arguments, check_bus, load_config
from rcm_hil.cli.run import VIRTUAL
from rcm_hil.config.errors import ConfigError
from rcm_hil.config.profile import load_drive_profile
from rcm_hil.drives import inspection, maintenance
from rcm_hil.drives.objects import (
    TYPES,
    Address,
    Value,
    decode,
    encode,
    parse_address,
    show,
    type_of,
)
from rcm_hil.drives.profile_check import check_profile, read_eds
from rcm_hil.drives.session import DriveBus
from rcm_hil.hardware.commissioning import refuse_hardware

EXIT_OK, EXIT_FAILED = 0, 1


def _node(text: str) -> int:
    try:
        node = int(text, 0)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is no node id") from None
    if not 1 <= node <= 127:
        raise argparse.ArgumentTypeError(f"node id {node} outside 1..127")
    return node


def _bus_arguments(parser: argparse.ArgumentParser, writes: bool) -> None:
    add_config_arguments(parser)
    parser.add_argument(
        "--bus",
        default=VIRTUAL,
        help="python-can interface (socketcan, pcan, …); 'virtual' (default): "
        "the bench's virtual bus, rcm_virtual",
    )
    parser.add_argument("--channel", help="CAN channel (default: the configuration's bus)")
    parser.add_argument("--bitrate", type=int, help="bit/s (default: the configuration's)")
    parser.add_argument(
        "--sdo-timeout", type=float, default=0.5, metavar="S", help="wait for each SDO answer, s"
    )
    parser.add_argument(
        "--profile",
        type=Path,
        metavar="PROFILE",
        help="drive profile (a file or a name in configs/drives/profiles: "
        "emulated, cia402, maxon_epos4); default: the joint's of that node "
        "in the configuration, else the generic CiA 402 one",
    )
    parser.add_argument("--json", action="store_true", help="print JSON")
    if writes:
        parser.add_argument(
            "--allow-hardware",
            action="store_true",
            help="needed on any interface but the bench's virtual bus",
        )


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("drives", help="look at and maintain the drives on a bus")
    commands = parser.add_subparsers(dest="drives_command", required=True, metavar="COMMAND")

    scan = commands.add_parser("scan", help="the nodes that answer, their device type and NMT")
    _bus_arguments(scan, writes=False)
    scan.add_argument(
        "--wait",
        type=float,
        default=0.5,
        metavar="S",
        help="how long to wait for answers and heartbeats, s",
    )
    scan.set_defaults(handler=_scan)

    status = commands.add_parser(
        "status", help="NMT and CiA 402 state, mode, errors (0x1001, 0x1003, 0x603F), identity"
    )
    _bus_arguments(status, writes=False)
    status.add_argument(
        "nodes",
        nargs="*",
        type=_node,
        metavar="NODE",
        help="node ids (default: every node that answers a scan)",
    )
    status.add_argument(
        "--wait",
        type=float,
        default=0.5,
        metavar="S",
        help="listen for heartbeats (the NMT state) this long first, s",
    )
    status.set_defaults(handler=_status)

    identify = commands.add_parser("identify", help="identity 0x1018, name, versions")
    _bus_arguments(identify, writes=False)
    identify.add_argument("node", type=_node)
    identify.set_defaults(handler=_identify)

    read = commands.add_parser("sdo-read", help="read one object over SDO")
    _bus_arguments(read, writes=False)
    read.add_argument("node", type=_node)
    read.add_argument("object", metavar="OBJECT", help="0xIIII or 0xIIII:SS")
    read.add_argument("--type", choices=TYPES, help="default: from the profile, else bytes")
    read.set_defaults(handler=_sdo_read)

    write = commands.add_parser("sdo-write", help="write one object over SDO")
    _bus_arguments(write, writes=True)
    write.add_argument("node", type=_node)
    write.add_argument("object", metavar="OBJECT", help="0xIIII or 0xIIII:SS")
    write.add_argument("value", metavar="VALUE", help="decimal or 0x hex; text for str")
    write.add_argument("--type", choices=TYPES, help="default: from the profile")
    write.set_defaults(handler=_sdo_write)

    reset = commands.add_parser(
        "fault-reset", help="a rising edge of controlword bit 7 (nothing else changes)"
    )
    _bus_arguments(reset, writes=True)
    reset.add_argument("nodes", nargs="+", type=_node, metavar="NODE")
    reset.add_argument(
        "--wait",
        type=float,
        default=1.0,
        metavar="S",
        help="wait this long for the drive to leave fault, s",
    )
    reset.set_defaults(handler=_fault_reset)

    nmt = commands.add_parser("nmt", help="an NMT command to nodes (never broadcast)")
    _bus_arguments(nmt, writes=True)
    nmt.add_argument(
        "nmt_command",
        choices=tuple(maintenance.NMT_COMMANDS),
        metavar="COMMAND",
        help=", ".join(maintenance.NMT_COMMANDS),
    )
    nmt.add_argument("nodes", nargs="+", type=_node, metavar="NODE")
    nmt.set_defaults(handler=_nmt)

    check = commands.add_parser(
        "check-profile", help="check a drive profile against a drive's EDS file"
    )
    check.add_argument("profile", type=Path, metavar="PROFILE")
    check.add_argument("eds", type=Path, metavar="EDS")
    check.add_argument("--json", action="store_true", help="print JSON")
    check.set_defaults(handler=_check_profile)


# --- shared --------------------------------------------------------------------------------


class _Context:
    """The parsed bus options: which bus, which profile per node."""

    def __init__(self, args: argparse.Namespace) -> None:
        config = load_config(args)
        self.interface = VIRTUAL_INTERFACE if args.bus == VIRTUAL else args.bus
        self.channel = args.channel or config.bus.channel
        self.bitrate = args.bitrate or config.bus.bitrate
        check_bus(self.interface, self.channel)
        self.writes = getattr(args, "allow_hardware", None) is not None
        if self.writes:
            refuse_hardware(
                self.interface,
                self.channel,
                args.allow_hardware,
                f"write to the drives on it (rcm-hil drives {args.drives_command})",
            )
        self.json = args.json
        self.sdo_timeout = args.sdo_timeout
        self._profile = load_drive_profile(args.profile) if args.profile else None
        self._by_node = {j.drive.node: j.drive.profile for j in config.joints}

    def profile(self, node: int) -> DriveProfile:
        if self._profile is not None:
            return self._profile
        return self._by_node.get(node, DriveProfile())

    @contextmanager
    def bus(self) -> Iterator[DriveBus]:
        """The session's bus. A command that writes is the channel's master while it runs: on
        the virtual bus a run's master (or another writing command) holding it refuses it."""
        with ExitStack() as held:
            if self.writes and self.interface == VIRTUAL_INTERFACE:
                try:
                    held.enter_context(MasterLock(self.channel))
                except ChannelError as taken:
                    raise ConfigError(
                        "--channel",
                        "",
                        f"{str(taken).partition(';')[0]}: rcm-hil "
                        f"drives writes only where no run commands the drives",
                    ) from None
            yield held.enter_context(
                DriveBus(
                    self.interface,
                    self.channel,
                    sdo_timeout=self.sdo_timeout,
                    bitrate=self.bitrate,
                )
            )


def _print(context_json: bool, data: object, plain: Callable[[], list[str]]) -> None:
    if context_json:
        print(json.dumps(data, indent=2))
    else:
        print("\n".join(plain()))


def _print_object(
    context: _Context, node: int, address: Address, kind: str | None, value: Value, sign: str
) -> None:
    """An object's value read (``sign`` "=") or written (":="), as JSON or one line; ``kind``
    None: raw bytes."""
    shown = kind or "bytes"
    _print(
        context.json,
        {
            "node": node,
            "object": str(address),
            "type": shown,
            "value": value.hex() if isinstance(value, bytes) else value,
        },
        lambda: [f"node {node} {address} {shown} {sign} {show(value, kind)}"],
    )


def _failed(message: str) -> int:
    print(message, file=sys.stderr)
    return EXIT_FAILED


# --- reading -------------------------------------------------------------------------------


def _scan(args: argparse.Namespace) -> int:
    context = _Context(args)
    with context.bus() as bus:
        found = inspection.scan(bus, wait=args.wait)
    where = f"{context.interface} {context.channel!r}"

    def plain(f: inspection.Found) -> str:
        vendor, product, revision, serial = (_reading(r, "u32") for r in f.identity)
        return (
            f"node {f.node}: device type 0x{f.device_type:08X}, NMT "
            f"{f.nmt or 'not heard (heartbeat off): pre-operational or operational'}, "
            f"{f.state or 'state unknown'}; vendor {vendor}, product {product}, "
            f"revision {revision}, serial {serial}"
        )

    _print(
        context.json,
        [f.to_json() for f in found],
        lambda: [*(plain(f) for f in found), f"{len(found)} node(s) answered on {where}"],
    )
    return EXIT_OK if found else EXIT_FAILED


def _reading(reading: inspection.Reading, kind: str | None = None) -> str:
    if reading.error is not None:
        return f"not read: {reading.error}"
    return show(reading.value, kind)


def _status_lines(s: inspection.Status) -> list[str]:
    name = s.identity.name.value if s.identity.name.error is None else "(no name)"
    word = _reading(s.statusword, "u16")
    register = _reading(s.error_register, "u8")
    bits = inspection.register_bits(s.error_register.value)
    code = _reading(s.error_code, "u16")
    meaning = inspection.error_meaning(s.error_code.value)
    if s.errors.error is not None:
        errors = f"not read: {s.errors.error}"
    else:
        errors = (
            ", ".join(f"0x{e:08X} ({inspection.error_meaning(e & 0xFFFF)})" for e in s.errors.value)
            or "empty"
        )
    ident = s.identity
    lines = [
        f"node {s.node}: {name}",
        f"  NMT:            {s.nmt or 'not heard (heartbeat off): pre-operational or operational'}",
        f"  CiA 402 state:  {s.state or 'unknown'} (statusword {word})",
        f"  mode 0x6061:    {_reading(s.mode, 'i8')}",
        f"  error register: {register}{' ' + ', '.join(bits) if bits else ''}",
        f"  error code:     {code}{' ' + meaning if meaning else ''}",
        f"  error field:    {errors}",
        f"  position:       {_reading(s.position, 'i32')} increments",
        f"  identity:       vendor {_reading(ident.vendor_id, 'u32')}"
        f"{' ' + ident.vendor if ident.vendor else ''}, product "
        f"{_reading(ident.product_code, 'u32')}, revision {_reading(ident.revision, 'u32')}, "
        f"serial {_reading(ident.serial, 'u32')}",
    ]
    return lines + [f"  heard:          {e}" for e in s.emcys]


def _status(args: argparse.Namespace) -> int:
    context = _Context(args)
    with context.bus() as bus:
        if args.nodes:
            bus.listen(args.wait)
            nodes = args.nodes
        else:
            nodes = [f.node for f in inspection.scan(bus, wait=args.wait)]
        states = [inspection.status(bus, node) for node in nodes]
    _print(
        context.json,
        [s.to_json() for s in states],
        lambda: [line for s in states for line in _status_lines(s)] or ["no node answered"],
    )
    return EXIT_OK if states and all(s.statusword.error is None for s in states) else EXIT_FAILED


def _identify(args: argparse.Namespace) -> int:
    context = _Context(args)
    with context.bus() as bus:
        ident = inspection.identify(bus, args.node)
    _print(
        context.json,
        ident.to_json(),
        lambda: [
            f"node {ident.node}",
            f"  device type:      {_reading(ident.device_type, 'u32')}",
            f"  name 0x1008:      {_reading(ident.name)}",
            f"  hardware 0x1009:  {_reading(ident.hardware_version)}",
            f"  software 0x100A:  {_reading(ident.software_version)}",
            f"  vendor id:        {_reading(ident.vendor_id, 'u32')}"
            f"{' ' + ident.vendor if ident.vendor else ''}",
            f"  product code:     {_reading(ident.product_code, 'u32')}",
            f"  revision:         {_reading(ident.revision, 'u32')}",
            f"  serial:           {_reading(ident.serial, 'u32')}",
        ],
    )
    return EXIT_OK if ident.device_type.error is None else EXIT_FAILED


def _kind(args: argparse.Namespace, context: _Context, address: Address) -> str | None:
    return args.type or type_of(address, context.profile(args.node))


def _sdo_read(args: argparse.Namespace) -> int:
    context = _Context(args)
    address = parse_address(args.object)
    kind = _kind(args, context, address)
    with context.bus() as bus:
        try:
            data = bus.sdo(args.node).upload(address.index, address.subindex)
        except SdoError as failed:
            return _failed(str(failed))
    try:
        value = decode(data, kind)
    except ValueError as bad:
        return _failed(f"node {args.node}: SDO {address}: {bad}")
    _print_object(context, args.node, address, kind, value, "=")
    return EXIT_OK


# --- writing -------------------------------------------------------------------------------


def _sdo_write(args: argparse.Namespace) -> int:
    context = _Context(args)
    address = parse_address(args.object)
    kind = _kind(args, context, address)
    if kind is None:
        raise ConfigError(
            "--type",
            "",
            f"{address} has no type in profile {context.profile(args.node).name!r}: give --type",
        )
    data = encode(args.value, kind)
    with context.bus() as bus:
        try:
            bus.sdo(args.node).download(address.index, address.subindex, data)
        except SdoError as failed:
            return _failed(str(failed))
    _print_object(context, args.node, address, kind, decode(data, kind), ":=")
    return EXIT_OK


def _fault_reset(args: argparse.Namespace) -> int:
    context = _Context(args)
    results = []
    with context.bus() as bus:
        for node in args.nodes:
            try:
                results.append(maintenance.fault_reset(bus, node, context.profile(node), args.wait))
            except SdoError as failed:
                return _failed(str(failed))

    def plain(r: maintenance.FaultReset) -> str:
        if not r.controlwords:
            return f"node {r.node}: not in fault ({r.before}): nothing sent"
        words = " → ".join(f"0x{w:04X}" for w in r.controlwords)
        first = (
            "NMT reset communication (the profile's quirk), then " if r.reset_communication else ""
        )
        return (
            f"node {r.node}: {r.before} (error 0x{r.error_code:04X} "
            f"{inspection.error_meaning(r.error_code)}): {first}controlword {words}: "
            f"now {r.after}"
        )

    _print(context.json, [r.to_json() for r in results], lambda: [plain(r) for r in results])
    failed = [r for r in results if r.controlwords and not r.cleared]
    return EXIT_FAILED if failed else EXIT_OK


def _nmt(args: argparse.Namespace) -> int:
    context = _Context(args)
    with context.bus() as bus:
        results = [maintenance.nmt(bus, args.nmt_command, node) for node in args.nodes]

    def plain(r: maintenance.NmtResult) -> str:
        booted = (
            ""
            if r.booted is None
            else (
                "; boot-up seen"
                if r.booted
                else f"; no boot-up within {maintenance.BOOT_TIMEOUT_S:g} s"
            )
        )
        return f"node {r.node}: NMT {r.command} sent{booted}"

    _print(context.json, [r.to_json() for r in results], lambda: [plain(r) for r in results])
    return EXIT_FAILED if any(r.booted is False for r in results) else EXIT_OK


# --- profile against EDS -------------------------------------------------------------------


def _check_profile(args: argparse.Namespace) -> int:
    profile = load_drive_profile(args.profile)
    try:
        eds = read_eds(args.eds)
    except OSError as exc:
        raise ConfigError(str(args.eds), "", exc.strerror or str(exc)) from None
    except Exception as exc:  # canopen's parser raises what configparser and int() raise
        raise ConfigError(str(args.eds), "", f"not an EDS canopen can read: {exc}") from None
    mismatches = check_profile(profile, eds)
    _print(
        args.json,
        {"profile": profile.name, "eds": str(args.eds), "mismatches": [str(m) for m in mismatches]},
        lambda: [
            *(f"mismatch: {m}" for m in mismatches),
            f"profile {profile.name!r} {'does not fit' if mismatches else 'fits'} "
            f"{args.eds}" + (f": {len(mismatches)} mismatch(es)" if mismatches else ""),
        ],
    )
    return EXIT_FAILED if mismatches else EXIT_OK
