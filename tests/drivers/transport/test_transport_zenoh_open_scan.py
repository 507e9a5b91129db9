"""Zenoh sessions are opened in one place only: drivers/transport/zenoh_session.py."""

import re
from pathlib import Path

ROOT = Path(__file__).parents[3]
SCANNED = ("drivers", "plant_emulator", "rcm_hil", "benchmarks")
ALLOWED = ROOT / "drivers" / "transport" / "zenoh_session.py"
# A call through the module, or a name imported from it.
OPENS = re.compile(r"\bzenoh\.open\(|from\s+zenoh\s+import\s[^\n]*\bopen\b")


def test_zenoh_open_is_called_only_by_the_session_module() -> None:
    offenders = [
        str(path.relative_to(ROOT))
        for package in SCANNED
        if (ROOT / package).is_dir()
        for path in (ROOT / package).rglob("*.py")
        if path != ALLOWED and OPENS.search(path.read_text(encoding="utf-8"))
    ]
    assert offenders == []
    assert "zenoh.open(" in ALLOWED.read_text(encoding="utf-8")
