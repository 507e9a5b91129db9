"""`configs/bench.yaml` and its includes load strictly; overrides reach included files; the
cross-field checks name what is wrong."""

import shutil
from pathlib import Path

import pytest

from rcm_hil.config.bench import DEFAULT_CONFIG, load_bench_config
from rcm_hil.config.errors import ConfigError
from rcm_hil.loop.safety import SafetyLimits


@pytest.fixture
def configs(tmp_path: Path) -> Path:
    """A private copy of the configs folder, to edit; returns its bench.yaml."""
    shutil.copytree(DEFAULT_CONFIG.parent, tmp_path / "configs")
    return tmp_path / "configs" / "bench.yaml"


def edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert text.count(old) == 1, f"{old!r} is not once in {path}"
    path.write_text(text.replace(old, new))


def test_default_configuration_loads():
    config = load_bench_config()
    assert config.duration == 10.0
    assert config.clock.period == 0.001 and config.bus.bitrate == 1_000_000
    assert [j.drive.node for j in config.joints] == [5, 6, 7]
    assert [j.name for j in config.joints] == ["joint 5", "joint 6", "joint 7"]
    assert [d.node for d in config.emulator.drives] == [5, 6, 7]
    # the included files
    assert config.controller.TYPE == "fsmcc" and config.trajectory.TYPE == "sinusoid"
    assert config.emulator.plant.substeps == 10 and config.emulator.plant.d5 == 0.9715
    assert config.safety == SafetyLimits()


def test_overrides_apply_in_order():
    config = load_bench_config(overrides=("duration=2.5", "clock.mode=lockstep", "duration=3"))
    assert config.duration == 3.0 and config.clock.mode == "lockstep"


def test_an_override_reaches_into_an_included_file():
    config = load_bench_config(overrides=("emulator.plant.substeps=5",))
    assert config.emulator.plant.substeps == 5
    assert config.emulator.plant.d5 == 0.9715  # the rest of the included file is kept
    assert config.emulator.drives == load_bench_config().emulator.drives


def test_an_override_of_an_unknown_key_names_it():
    with pytest.raises(ConfigError) as raised:
        load_bench_config(overrides=("clock.perod=0.002",))
    assert raised.value.key_path == "clock.perod" and "unknown key" in str(raised.value)


def test_an_override_through_a_missing_key_names_it():
    with pytest.raises(ConfigError) as raised:
        load_bench_config(overrides=("clok.period=0.002",))
    assert raised.value.source == "--set" and raised.value.key_path == "clok"


def test_an_unknown_key_in_an_included_file_names_that_file(configs):
    plant = configs.parent / "plant" / "rcm_paper.yaml"
    edit(plant, "substeps: 10", "substepz: 10")
    with pytest.raises(ConfigError) as raised:
        load_bench_config(configs)
    assert raised.value.source == str(plant)
    assert raised.value.key_path == "emulator.plant.substepz"
    assert str(raised.value).startswith(f"{plant}: emulator.plant.substepz: unknown key")


def test_an_unknown_key_in_an_overridden_included_file_still_names_that_file(configs):
    plant = configs.parent / "plant" / "rcm_paper.yaml"
    edit(plant, "d5: 0.9715", "d6: 0.9715")
    with pytest.raises(ConfigError) as raised:
        load_bench_config(configs, ("emulator.plant.substeps=5",))
    assert raised.value.key_path == "emulator.plant.d6"
    assert raised.value.source == str(plant)


def test_a_duplicate_key_in_an_included_file_names_file_and_line(configs):
    trajectory = configs.parent / "trajectories" / "sinusoid.yaml"
    edit(trajectory, "type: sinusoid\n", "type: sinusoid\ntype: quintic\n")
    with pytest.raises(ConfigError) as raised:
        load_bench_config(configs)
    assert raised.value.source == str(trajectory)
    assert "duplicate key 'type'" in raised.value.reason


def test_a_value_out_of_range_names_file_and_key():
    with pytest.raises(ConfigError) as raised:
        load_bench_config(overrides=("duration=-1",))
    assert raised.value.source == str(DEFAULT_CONFIG) and raised.value.key_path == "duration"
    assert "below the minimum" in raised.value.reason


def test_duplicate_joint_node_ids_are_rejected(configs):
    edit(configs, "drive: {node: 6,", "drive: {node: 5,")
    with pytest.raises(ConfigError) as raised:
        load_bench_config(configs)
    assert raised.value.source == str(configs)
    assert "three distinct node ids" in raised.value.reason and "[5, 5, 7]" in raised.value.reason


def test_emulated_drive_nodes_must_be_the_joints(configs):
    edit(configs.parent / "drives" / "emulated.yaml", "- node: 7", "- node: 8")
    with pytest.raises(ConfigError) as raised:
        load_bench_config(configs)
    assert "emulated drive nodes [5, 6, 8] differ from the joints' [5, 6, 7]" in str(raised.value)


def test_emulated_drive_nodes_do_not_matter_when_nothing_is_emulated(configs):
    edit(configs.parent / "drives" / "emulated.yaml", "- node: 7", "- node: 8")
    config = load_bench_config(configs, ("bus.emulate=false",))
    assert [d.node for d in config.emulator.drives] == [5, 6, 8]


def test_an_empty_safety_position_range_names_the_section():
    with pytest.raises(ConfigError) as raised:
        load_bench_config(overrides=("safety.q_min=[1.3, -1.2, -0.05]",))
    assert raised.value.key_path == "safety" and "q_min[0] = 1.3" in raised.value.reason


def test_a_file_that_is_not_a_mapping_is_rejected(tmp_path):
    path = tmp_path / "bench.yaml"
    path.write_text("- 1\n- 2\n")
    with pytest.raises(ConfigError, match="expected a mapping at the top level") as raised:
        load_bench_config(path)
    assert raised.value.source == str(path)


def test_a_missing_file_is_a_config_error(tmp_path):
    with pytest.raises(ConfigError) as raised:
        load_bench_config(tmp_path / "nope.yaml")
    assert raised.value.source == str(tmp_path / "nope.yaml")


# 0 counts, and 1,000 m on joint 7: 5.4 · 10⁹ counts (5.4 million per m), beyond 0xFFFFFFFF.
@pytest.mark.parametrize("window", ["0", "1000.0"])
def test_a_following_error_window_that_switches_the_drives_check_off_is_refused(tmp_path, window):
    text = DEFAULT_CONFIG.read_text().replace(
        "following_error: 0.015", f"following_error: {window}"
    )
    path = tmp_path / "bench.yaml"
    path.write_text(text)
    for include in DEFAULT_CONFIG.parent.iterdir():
        if include.is_dir():
            (tmp_path / include.name).symlink_to(include)
    with pytest.raises(ConfigError) as raised:
        load_bench_config(path)
    assert "joints[2]" in str(raised.value) and "switch the drive's check off" in str(raised.value)


def test_an_override_reaches_an_item_of_an_included_list_by_its_number():
    config = load_bench_config(overrides=("emulator.drives.1.thermal_time_constant_s=0.5",))
    assert [d.thermal_time_constant_s for d in config.emulator.drives] == [20.0, 0.5, 20.0]
    with pytest.raises(ConfigError) as raised:
        load_bench_config(overrides=("emulator.drives.1.thermal=0.5",))
    assert "emulator.drives[1].thermal" in str(raised.value)


def test_the_sync_source_is_periodic_in_realtime_off_the_bench_virtual_bus():
    from rcm_hil.config.bench import periodic_sync

    assert not periodic_sync(load_bench_config())  # rcm_virtual: the burst
    assert periodic_sync(
        load_bench_config(overrides=("bus.interface=virtual", "bus.emulate=false"))
    )
    assert not periodic_sync(
        load_bench_config(
            overrides=("bus.interface=virtual", "bus.emulate=false", "clock.mode=lockstep")
        )
    )
    assert not periodic_sync(
        load_bench_config(
            overrides=("bus.interface=virtual", "bus.emulate=false", "clock.sync=burst")
        )
    )


@pytest.mark.parametrize(
    "overrides",
    [
        ("clock.sync=periodic",),
        (
            "bus.interface=virtual",
            "bus.emulate=false",
            "clock.mode=lockstep",
            "clock.sync=periodic",
        ),
    ],
)
def test_a_periodic_sync_where_it_cannot_run_is_refused(overrides):
    with pytest.raises(ConfigError, match=r"clock\.sync: periodic needs the realtime clock"):
        load_bench_config(overrides=overrides)


def test_the_approach_must_keep_within_the_safety_speed_limit():
    with pytest.raises(ConfigError, match=r"approach.max_speed\[2\] = 0.1 is beyond"):
        load_bench_config(overrides=("approach.max_speed=[0.8,0.8,0.1]",))
