"""The Zenoh session policy: loopback only, no scouting, unless a remote bench opts in."""

import json
import os
import socket
import stat
from pathlib import Path

import pytest
import zenoh

from drivers.transport.zenoh_session import (
    ZenohConfigError,
    ZenohOpenError,
    build_config,
    default_endpoint,
    effective_config_problems,
    endpoint_problem,
    open_session,
    unix_socket_path,
)


@pytest.mark.parametrize(
    "endpoint",
    [
        "unixsock-stream//tmp/rcm/bus.sock",
        "tcp/127.0.0.1:7447",
        "tcp/127.8.9.10:7447",
        "udp/127.0.0.1:7447",
        "tcp/[::1]:7447",
        "tcp/localhost:7447",
        "tcp/127.0.0.1:7447#iface=lo",
    ],
)
def test_loopback_endpoints_are_accepted(endpoint: str) -> None:
    assert endpoint_problem(endpoint) is None


@pytest.mark.parametrize(
    "endpoint",
    [
        "tcp/0.0.0.0:7447",
        "tcp/[::]:7447",
        "tcp/192.168.1.10:7447",
        "tcp/example.com:7447",
        "quic/127.0.0.1:7447",
        "tls/localhost:7447",
        "unixsock-stream/" + "/tmp/" + "x" * 120,
        "no-slash",
    ],
)
def test_other_endpoints_are_refused_naming_key_and_reason(endpoint: str) -> None:
    with pytest.raises(ZenohConfigError, match="listen/endpoints: ") as info:
        build_config(listen=[endpoint], mode="router")
    assert endpoint in str(info.value)
    with pytest.raises(ZenohConfigError, match="connect/endpoints"):
        build_config(connect=[endpoint], mode="client")


def test_built_config_has_scouting_and_gossip_off_and_only_the_given_endpoints() -> None:
    config = build_config(listen=["tcp/127.0.0.1:7447"], mode="router")
    assert effective_config_problems(config) == []
    assert config.get_json("scouting/multicast/enabled") == "false"
    assert config.get_json("scouting/gossip/enabled") == "false"
    assert config.get_json("listen/endpoints") == '["tcp/127.0.0.1:7447"]'
    assert config.get_json("connect/endpoints") == "[]"


def test_zenoh_defaults_break_the_policy() -> None:
    # Guards the premise of build_config: an untouched config scouts and listens widely.
    problems = effective_config_problems(zenoh.Config())
    assert any(p.startswith("scouting/multicast/enabled") for p in problems)
    assert any(p.startswith("scouting/gossip/enabled") for p in problems)
    assert any("tcp/[::]:7447" in p for p in problems)


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "zenoh.json5"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "text, key",
    [
        (
            "{ scouting: { multicast: { enabled: true }, gossip: { enabled: false } } }",
            "scouting/multicast/enabled",
        ),
        ("{ scouting: { gossip: { enabled: true } } }", "scouting/gossip/enabled"),
        ('{ listen: { endpoints: ["tcp/0.0.0.0:7447"] } }', "listen/endpoints"),
        ('{ connect: { endpoints: ["tcp/10.0.0.2:7447"] } }', "connect/endpoints"),
    ],
)
def test_config_files_that_scout_or_leave_loopback_are_refused(
    tmp_path: Path, text: str, key: str
) -> None:
    with pytest.raises(ZenohConfigError, match=key) as info:
        build_config(mode="router", config_file=write(tmp_path, text))
    assert str(tmp_path) in str(info.value)


def test_a_router_config_file_without_listen_inherits_the_wide_default(tmp_path: Path) -> None:
    with pytest.raises(ZenohConfigError, match=r"listen/endpoints: 'tcp/\[::\]:7447'"):
        build_config(mode="router", config_file=write(tmp_path, "{}"))


def test_unset_scouting_in_a_file_is_turned_off(tmp_path: Path) -> None:
    config = build_config(
        mode="router", listen=["tcp/127.0.0.1:7447"], config_file=write(tmp_path, "{}")
    )
    assert effective_config_problems(config) == []


def test_allow_remote_accepts_but_never_turns_multicast_on(tmp_path: Path) -> None:
    config = build_config(connect=["tcp/192.168.1.10:7447"], mode="client", allow_remote=True)
    assert config.get_json("scouting/multicast/enabled") == "false"
    assert config.get_json("scouting/gossip/enabled") == "false"
    # A user's own remote-bench file (not shipped, never opened here): the opt-in honours it.
    remote_file = write(tmp_path, "{ scouting: { multicast: { enabled: true } } }")  # not ours
    config = build_config(mode="client", config_file=remote_file, allow_remote=True)
    assert config.get_json("scouting/multicast/enabled") == "true"


def test_the_remote_example_is_refused_by_default_and_accepted_when_opted_in() -> None:
    example = Path(__file__).parents[3] / "configs" / "zenoh" / "remote-example.json5"
    with pytest.raises(ZenohConfigError, match="loopback"):
        build_config(mode="client", config_file=example)
    config = build_config(mode="client", config_file=example, allow_remote=True)
    assert config.get_json("scouting/multicast/enabled") == "false"


def test_a_client_does_not_listen() -> None:
    with pytest.raises(ZenohConfigError, match="client does not listen"):
        build_config(listen=["tcp/127.0.0.1:7447"], mode="client")


def test_default_endpoint_is_a_private_unix_socket(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.setenv("XDG_RUNTIME_DIR", str(tmp_path))
    endpoint = default_endpoint("bench")
    assert endpoint == f"unixsock-stream/{tmp_path}/rcm-hil/bench.sock"
    assert stat.S_IMODE((tmp_path / "rcm-hil").stat().st_mode) == 0o700
    monkeypatch.delenv("XDG_RUNTIME_DIR")
    assert default_endpoint("bench") == f"unixsock-stream//tmp/rcm-hil-{os.getuid()}/bench.sock"
    with pytest.raises(ZenohConfigError):
        default_endpoint("../etc")


def test_a_stale_socket_file_is_removed_before_listening(endpoint: str) -> None:
    path = unix_socket_path(endpoint)
    stale = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    stale.bind(path)
    stale.close()  # leaves the file behind, as a killed process does
    Path(path + ".lock").touch()
    session = open_session(listen=[endpoint], mode="router")
    try:
        client = open_session(connect=[endpoint], mode="client")
        client.close()
    finally:
        session.close()


def test_a_live_listener_is_not_removed(endpoint: str) -> None:
    session = open_session(listen=[endpoint], mode="router")
    try:
        with pytest.raises(ZenohOpenError, match=f"listen on {endpoint}"):
            open_session(listen=[endpoint], mode="router")
        assert os.path.exists(unix_socket_path(endpoint))
    finally:
        session.close()


def test_a_lockstep_session_waits_longer_before_it_drops():
    wait = "transport/link/tx/queue/congestion_control/drop/wait_before_drop"
    assert json.loads(build_config().get_json(wait)) == 1000  # Zenoh's 1 ms
    assert json.loads(build_config(wait_before_drop=0.1).get_json(wait)) == 100_000  # µs
