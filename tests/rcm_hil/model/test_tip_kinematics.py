"""The tip's forward kinematics against the generic DH chain of the test oracle."""

import math
import random

import numpy as np
from dh_reference_model import Frames

from rcm_hil.model.forward_kinematics import tip_position

D5 = 0.9715


def test_the_tip_is_the_origin_of_frame_3_of_the_dh_chain():
    rng = random.Random(3)
    samples = [
        (rng.uniform(-math.pi, math.pi), rng.uniform(-math.pi, math.pi), rng.uniform(-0.2, 0.3))
        for _ in range(50)
    ]
    expected = np.array([Frames(q, D5).origin[3] for q in samples])
    np.testing.assert_allclose(tip_position(np.array(samples), D5), expected, atol=1e-12)


def test_at_zero_angles_the_tip_is_q7_above_the_remote_centre():
    np.testing.assert_allclose(tip_position(np.array([0.0, 0.0, 0.1]), D5), (0, 0, D5 + 0.1))
