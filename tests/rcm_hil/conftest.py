"""Real Zenoh sessions on a Unix socket in a fresh run directory: one router, one client."""

import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest
import zenoh

from drivers.transport.zenoh_session import open_session


@pytest.fixture
def run_dir() -> Iterator[Path]:
    path = Path(tempfile.mkdtemp(dir="/tmp", prefix="rcm-test-"))
    yield path
    shutil.rmtree(path, ignore_errors=True)


@pytest.fixture
def endpoint(run_dir: Path) -> str:
    return f"unixsock-stream/{run_dir}/zenoh.sock"


@pytest.fixture
def router(endpoint: str) -> Iterator[zenoh.Session]:
    session = open_session(listen=[endpoint], mode="router")
    yield session
    session.close()


@pytest.fixture
def client(router: zenoh.Session, endpoint: str) -> Iterator[zenoh.Session]:
    session = open_session(connect=[endpoint], mode="client")
    yield session
    session.close()
