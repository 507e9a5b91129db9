"""EDS files and drive profiles: the emulated drive's EDS (rcm-hil emulate --export-eds) parsed
back by `canopen` and checked against the emulated profile and altered ones, and a generic CiA
402 EDS written by hand from the standard (data/cia402_generic.eds) against the generic profile.
"""

import dataclasses
import re
from pathlib import Path

import canopen
import pytest

from drivers.master.profile import DriveProfile, MappedObject, PdoMapping
from plant_emulator.firmware.drive_objects import build_drive_dictionary
from plant_emulator.firmware.params import default_drive_params
from rcm_hil.cli.main import main
from rcm_hil.config.profile import load_drive_profile
from rcm_hil.drives.profile_check import check_profile, read_eds

GENERIC_EDS = Path(__file__).with_name("data") / "cia402_generic.eds"


@pytest.fixture(scope="module")
def exported(tmp_path_factory) -> Path:
    directory = tmp_path_factory.mktemp("eds")
    assert main(["emulate", "--export-eds", str(directory)]) == 0
    return directory


def test_export_writes_one_eds_per_emulated_drive_that_canopen_reads_back(exported):
    assert sorted(p.name for p in exported.iterdir()) == [
        "emulated_node5.eds",
        "emulated_node6.eds",
        "emulated_node7.eds",
    ]
    eds = canopen.import_od(str(exported / "emulated_node7.eds"))
    params = default_drive_params()[2]
    # Every object of the emulated dictionary, with its type, access, mapping and default.
    for entry in build_drive_dictionary(params):
        var = eds.get_variable(entry.index, entry.subindex)
        assert var is not None, (hex(entry.index), entry.subindex)
        assert var.access_type == entry.access.value
        assert var.pdo_mappable == entry.pdo_mappable
        assert var.default == entry.default
    assert eds.get_variable(0x6076).default == 50  # node 7's rated torque, mN·m
    assert eds.get_variable(0x6071).data_type == canopen.objectdictionary.INTEGER16
    assert eds.get_variable(0x607D, 1).default == -0x80000000  # a negative default survives
    assert eds.device_information.product_name == params.name
    assert eds.device_information.product_number == params.identity.product_code


def test_the_emulated_profile_fits_the_emulated_drives_eds(exported):
    profile = load_drive_profile(Path("emulated"))
    for path in exported.iterdir():
        assert check_profile(profile, read_eds(path)) == []


def names(mismatches) -> list[str]:
    return [str(m) for m in mismatches]


def test_an_altered_profile_names_each_mismatch(exported):
    emulated = load_drive_profile(Path("emulated"))
    mapping = emulated.pdo
    altered = dataclasses.replace(
        emulated,
        device_type=0x00020191,
        rated_torque_mnm=123,
        pdo=PdoMapping(
            rpdo1=mapping.rpdo1,
            rpdo2=mapping.rpdo2,
            tpdo1=(mapping.tpdo1[0], MappedObject(0x606C, 16, True)),
            tpdo2=(MappedObject(0x6041, 16, True), mapping.tpdo2[1]),
        ),
    )
    found = names(check_profile(altered, read_eds(exported / "emulated_node5.eds")))
    assert found == [
        "0x606C:00 mapped in tpdo1: INTEGER32 in the EDS, the profile expects INTEGER16",
        "0x6041:00 mapped in tpdo2: UNSIGNED16 in the EDS, the profile expects INTEGER16",
        "0x1000:00 device type: 0x00020192 in the EDS, the profile expects 0x00020191",
        "0x6076:00 motor rated torque: 200 mN·m in the EDS, the profile expects 123 mN·m",
    ]


def edited(source: Path, target: Path, section: str, key: str, value: str | None) -> Path:
    """`source` with `key` of `[section]` set to `value` (None: the whole section dropped)."""
    text = source.read_text()
    block = re.search(rf"^\[{section}\]\n(?:[^\[\n][^\n]*\n?)*", text, re.MULTILINE)
    assert block is not None, section
    if value is None:
        new = ""
    else:
        new = re.sub(rf"^{key}=.*$", f"{key}={value}", block[0], flags=re.MULTILINE)
    target.write_text(text.replace(block[0], new))
    return target


def test_a_drive_that_lacks_what_the_profile_needs_is_named_object_by_object(exported, tmp_path):
    profile = load_drive_profile(Path("emulated"))
    path = exported / "emulated_node5.eds"
    path = edited(path, tmp_path / "a.eds", "6077", "PDOMapping", "0x0")
    path = edited(path, tmp_path / "b.eds", "6060", "AccessType", "ro")
    path = edited(path, tmp_path / "c.eds", "6072", "", None)
    path = edited(path, tmp_path / "d.eds", "6502", "DefaultValue", "0x1")
    assert names(check_profile(profile, read_eds(path))) == [
        "0x6077:00 mapped in tpdo2: not PDO-mappable in the EDS, the profile maps it in tpdo2",
        "0x6060:00 modes of operation: access ro in the EDS, the master writes it",
        "0x6072:00 max torque: missing from the EDS",
        "0x6502:00 supported drive modes: 0x00000001 in the EDS lacks bit 9: no cyclic "
        "synchronous torque",
    ]


def test_the_generic_profile_fits_a_generic_cia402_eds_written_from_the_standard():
    generic = load_drive_profile(Path("cia402"))
    assert generic.name == DriveProfile().name
    assert check_profile(generic, read_eds(GENERIC_EDS)) == []


@pytest.mark.parametrize("profile", ["emulated", "cia402", "maxon_epos4"])
def test_every_shipped_profile_loads(profile):
    assert load_drive_profile(Path(profile)).pdo == PdoMapping()


def test_check_profile_command_exits_0_when_it_fits_and_1_naming_each_mismatch(
    exported, tmp_path, capsys
):
    assert main(["drives", "check-profile", "cia402", str(GENERIC_EDS)]) == 0
    assert "fits" in capsys.readouterr().out
    broken = edited(GENERIC_EDS, tmp_path / "broken.eds", "6071", "DataType", "0x0006")
    assert (
        main(["drives", "check-profile", "configs/drives/profiles/cia402.yaml", str(broken)]) == 1
    )
    out = capsys.readouterr().out
    assert (
        "mismatch: 0x6071:00 mapped in rpdo1: UNSIGNED16 in the EDS, the profile expects INTEGER16"
    ) in out
    assert "does not fit" in out and "1 mismatch(es)" in out


def test_check_profile_refuses_what_is_not_an_eds_as_bad_input(tmp_path, capsys):
    junk = tmp_path / "junk.eds"
    junk.write_text("not an eds\n")
    assert main(["drives", "check-profile", "cia402", str(junk)]) == 2
    assert "junk.eds" in capsys.readouterr().err
    assert main(["drives", "check-profile", str(tmp_path / "none.yaml"), str(GENERIC_EDS)]) == 2


def test_export_into_an_unwritable_place_is_bad_input(capsys):
    assert main(["emulate", "--export-eds", "/proc/rcm-hil-no"]) == 2
    assert "--export-eds" in capsys.readouterr().err
