"""Drive formula and perceptual schemas [paper 3.2, 3.3, 3.6, 3.8, 3.10]."""

import numpy as np
import pytest

from tamwg_mj.model.drive import Drive
from tamwg_mj.model.params import DriveParams, SchemaParams
from perception.compass import absolute_direction
from tamwg_mj.model.schemas import AffordancesPS, DynamicRL, LandmarksPS, WallsPS, turn_to_cell


@pytest.mark.parametrize("ate,seen", [(False, False), (True, False), (False, True), (True, True)])
def test_drive_formula(ate, seen):
    p = DriveParams(max_hunger=1.0, initial=0.5, alpha=0.003, reduction=0.2, incentive=0.15)
    drive = Drive(p)
    out = drive.step(ate=ate, food_seen=seen)
    phv, d = 0.5, 0.5
    r = 0.2 if ate else 0.0
    i = 0.15 if (seen and not ate) else 0.0
    assert out.hunger == pytest.approx(((phv + 0.003 * d) - r * phv) + i * d)
    assert out.reward == pytest.approx((phv / 1.0) * r)


def test_drive_stays_in_range():
    drive = Drive(DriveParams(initial=0.99))
    for _ in range(200):
        drive.step(ate=False, food_seen=True)
    assert 0.0 <= drive.hunger <= 1.0


def _peaks(schema):
    inner = (schema[1:-1] > schema[:-2]) & (schema[1:-1] >= schema[2:]) & (schema[1:-1] > 0.5)
    return sorted(np.flatnonzero(inner) + 1)


def test_affordance_bumps_at_known_angles():
    aps = AffordancesPS(SchemaParams())
    assert _peaks(aps((0.0,))) == [40]
    assert _peaks(aps((90.0,))) == [22]          # left turn, left half of the schema
    assert _peaks(aps((-90.0,))) == [58]
    s = aps((180.0,))
    assert s[4] == pytest.approx(1.0) and s[76] == pytest.approx(1.0)
    assert turn_to_cell(45.0) == 31


def test_eight_arm_maze_gives_nine_peaks():
    aps = AffordancesPS(SchemaParams())
    s = aps(tuple(float(t) for t in range(-135, 181, 45)))
    assert _peaks(s) == [4, 13, 22, 31, 40, 49, 58, 67, 76]      # -180 and +180 apart
    assert np.count_nonzero(s > 0.99) == 9


def test_walls_schema_is_complement():
    aps = AffordancesPS(SchemaParams())((0.0, 180.0))
    assert np.allclose(WallsPS()(aps) + aps, 1.0)


def test_landmark_schema_has_160_cells_and_codes_angle_and_distance():
    lps = LandmarksPS(SchemaParams(landmark_max_distance=5.0), ("red", "blue", "yellow"))
    out = lps({"red": (0.0, 2.5), "yellow": (90.0, 0.0)})
    assert out.shape == (3, 160)
    assert np.argmax(out[0, :80]) == 40 and np.argmax(out[0, 80:]) == 40
    assert not out[1].any()                      # blue unseen -> zeros
    assert np.argmax(out[2, :80]) == 21 and np.argmax(out[2, 80:]) == 2


def test_dynamic_rl_moves_with_the_rat_and_resets():
    drl = DynamicRL(SchemaParams(), (-1.75, 1.75, 0.0, 2.5))
    drl.reset((0.0, 0.25))
    a0 = np.unravel_index(np.argmax(drl()), (50, 50))
    drl.move(0.0, 1.0)
    a1 = np.unravel_index(np.argmax(drl()), (50, 50))
    assert a1[1] == a0[1] and a1[0] > a0[0]
    drl.reset((0.0, 0.25))
    assert np.unravel_index(np.argmax(drl()), (50, 50)) == a0


def test_direction_arithmetic():
    assert absolute_direction(2, 90) == 4       # north, turn left -> west
    assert absolute_direction(2, -90) == 0      # north, turn right -> east
    assert absolute_direction(2, 180) == 6
