"""Drive formula and perceptual schemas [paper 3.2, 3.3, 3.6, 3.8, 3.10]."""

import numpy as np
import pytest

from tamwg_mj.model.drive import Drive
from tamwg_mj.model.params import DriveParams, SchemaParams
from perception.compass import absolute_direction
from tamwg_mj.model.schemas import AffordancesPS, DynamicRL, LandmarksPS, WallsPS, turn_to_cell


@pytest.mark.parametrize("mhv,phv", [(1.0, 0.2), (1.0, 0.9), (20.0, 6.0), (20.0, 19.0)])
@pytest.mark.parametrize("ate,seen", [(False, False), (True, False), (False, True), (True, True)])
def test_drive_formula(ate, seen, mhv, phv):
    """hv = ((phv + alpha*d) - r*phv) + i*d with d = mhv - phv, rv = (phv/mhv)*r [paper 3.2],
    at starting levels where d differs from phv and maxima other than 1."""
    p = DriveParams(max_hunger=mhv, initial=phv, alpha=0.003, reduction=0.2, incentive=0.15)
    out = Drive(p).step(ate=ate, food_seen=seen)
    d = mhv - phv
    r = 0.2 if ate else 0.0
    i = 0.15 if (seen and not ate) else 0.0
    assert out.hunger == pytest.approx(min(((phv + 0.003 * d) - r * phv) + i * d, mhv))
    assert out.reward == pytest.approx((phv / mhv) * r)
    assert out.previous == phv


def test_hunger_grows_towards_its_maximum_and_eating_reduces_it():
    drive = Drive(DriveParams(max_hunger=20.0, initial=5.0, alpha=0.1))
    levels = [drive.step(ate=False, food_seen=False).hunger for _ in range(30)]
    assert all(b > a for a, b in zip(levels, levels[1:])) and levels[-1] < 20.0
    # The gap to the maximum shrinks by (1 - alpha) per step.
    assert 20.0 - levels[-1] == pytest.approx((20.0 - 5.0) * 0.9 ** 30)
    before = drive.hunger
    assert drive.step(ate=True, food_seen=True).hunger < before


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
