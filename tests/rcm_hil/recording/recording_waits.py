"""Waiting for Zenoh to settle in the recording tests, without fixed sleeps."""

import time

import zenoh


def wait_for(predicate, timeout: float = 5.0) -> bool:
    """Poll ``predicate`` until true or ``timeout`` s; the bound is never reached when passing."""
    deadline = time.monotonic() + timeout
    while not (done := predicate()) and time.monotonic() < deadline:
        time.sleep(0.01)
    return done


def wait_subscribed(session: zenoh.Session, key: str) -> None:
    """Return once a subscriber somewhere matches ``key`` (so nothing published is missed)."""
    probe = session.declare_publisher(key)
    try:
        assert wait_for(lambda: probe.matching_status.matching), f"nobody subscribes to {key}"
    finally:
        probe.undeclare()
