"""The host and versions a recording carries (rcm_hil.provenance)."""

import platform
import socket

from rcm_hil import provenance


def test_names_the_host_the_interpreter_and_every_distribution() -> None:
    found = provenance.provenance()
    assert found["host"] == socket.gethostname()
    versions = found["versions"]
    assert versions["python"] == platform.python_version()
    assert set(versions) == {"python", *provenance.DISTRIBUTIONS}
    assert versions["rcm-hil"] != "not installed"


def test_a_missing_distribution_is_said_not_installed(monkeypatch) -> None:
    monkeypatch.setattr(provenance, "DISTRIBUTIONS", ("no-such-distribution-rcm",))
    assert provenance.provenance()["versions"]["no-such-distribution-rcm"] == "not installed"
