"""Drive faults of the emulator: their text form, its checks, and what an obstacle does to
the plant's joint."""

import pytest

from plant_emulator.faults import DriveFault, obstacle
from plant_emulator.params import default_plant_params


@pytest.mark.parametrize(
    ("text", "fault"),
    [
        ("silent:node=6,at=0.3", DriveFault("silent", 6, 0.3)),
        ("reboot:node=5", DriveFault("reboot", 5)),
        ("emcy:node=5,at=0.3,code=0x4210", DriveFault("emcy", 5, 0.3, code=0x4210)),
        ("sync_lost:node=7,at=0.3,duration=0.05", DriveFault("sync_lost", 7, 0.3, 0.05)),
        ("locked:node=6,at=0.05", DriveFault("locked", 6, 0.05)),
        ("encoder_frozen:node=5,at=1,duration=0.5", DriveFault("encoder_frozen", 5, 1.0, 0.5)),
        (
            "encoder_spike:node=5,at=0.3,counts=-0x100",
            DriveFault("encoder_spike", 5, 0.3, counts=-256),
        ),
        (
            "torque_limit:node=6,at=0.2,permille=300",
            DriveFault("torque_limit", 6, 0.2, permille=300),
        ),
    ],
)
def test_the_text_form_gives_the_fault(text, fault):
    assert DriveFault.parse(text) == fault


@pytest.mark.parametrize(
    ("text", "named"),
    [
        ("encoder_spike:node=5,at=0.3", "counts=0"),  # a spike of nothing
        ("encoder_frozen:node=5,counts=7", "counts=7"),  # counts belong to a spike
        ("locked:node=6,duration=1", "duration=1"),  # an obstacle stays
        ("encoder_spike:node=5,counts=x", "'x'"),
        ("jam:node=5", "jam"),
        ("silent:node=6,when=3", "when=3"),
        ("torque_limit:node=6", "permille=None"),  # a limit of what?
        ("emcy:node=6,permille=100", "permille=100"),  # a limit belongs to torque_limit
        ("torque_limit:node=6,permille=70000", "permille=70000"),  # 0x6072 is u16
    ],
)
def test_a_fault_that_cannot_be_injected_is_named(text, named):
    with pytest.raises(ValueError) as raised:
        DriveFault.parse(text)
    assert text in str(raised.value) and named in str(raised.value)


def test_an_obstacle_is_an_end_stop_where_the_joint_is_against_its_motion():
    params = default_plant_params()
    forward = obstacle(params, 1, 0.1, 0.4)  # joint 6 moving up at 0.1 rad
    assert forward.joints[1].q_max == 0.1 and forward.joints[1].q_min == params.joints[1].q_min
    backward = obstacle(params, 2, 0.05, -0.01)  # joint 7 moving out at 50 mm
    assert backward.joints[2].q_min == 0.05 and backward.joints[2].q_max == params.joints[2].q_max
    assert forward.joints[0] == params.joints[0] and backward.joints[:2] == params.joints[:2]
    # behind the obstacle the plant's start point would be unreachable: it moves along
    assert obstacle(params, 1, -0.2, 0.3).q0[1] == -0.2
