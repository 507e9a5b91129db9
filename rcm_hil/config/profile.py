"""Loading a drive profile (drivers.master.profile.DriveProfile) strictly from its YAML file."""

from pathlib import Path

from drivers.master.profile import DriveProfile
from rcm_hil.config.convert import from_data
from rcm_hil.config.yaml_file import read_yaml

PROFILES = Path(__file__).resolve().parents[2] / "configs" / "drives" / "profiles"


def load_drive_profile(path: Path) -> DriveProfile:
    """The profile in `path`, or in configs/drives/profiles/`path`.yaml for a bare name
    (emulated, cia402, maxon_epos4); ConfigError names the file, the key and the reason."""
    if not path.suffix and not path.exists() and (PROFILES / f"{path}.yaml").is_file():
        path = PROFILES / f"{path}.yaml"
    return from_data(DriveProfile, read_yaml(path), str(path))
