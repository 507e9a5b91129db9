import pytest

from rcm_hil.telemetry import keys


def test_keys_of_a_run_follow_the_design_key_space():
    assert keys.controller_state("r1") == "rcm/r1/controller/state"
    assert keys.plant_truth("r1") == "rcm/r1/plant/truth"
    assert keys.drive_status("r1", 5) == "rcm/r1/drives/5/status"
    assert keys.events("r1") == "rcm/r1/events"
    assert keys.run_metadata("r1") == "rcm/r1/run/metadata"
    assert keys.alive("r1", "recorder") == "rcm/r1/alive/recorder"
    assert keys.can_channel("r1", "vcan0") == "rcm/r1/can/vcan0"
    assert keys.all_keys("r1") == "rcm/r1/**"


@pytest.mark.parametrize("run_id", ["", "a/b", "a*", "x$y", "q?", "h#", "sp ace"])
def test_run_ids_that_are_not_one_key_chunk_are_refused(run_id):
    with pytest.raises(ValueError, match="run id"):
        keys.run_prefix(run_id)


@pytest.mark.parametrize("node", [0, 128])
def test_node_ids_outside_canopen_range_are_refused(node):
    with pytest.raises(ValueError, match=r"1\.\.127"):
        keys.drive_status("r1", node)


def test_relative_key_strips_the_run_prefix_and_ignores_other_runs():
    assert keys.relative("r1", "rcm/r1/drives/6/status") == "drives/6/status"
    assert keys.relative("r1", "rcm/r10/events") is None
