"""The wall geometry that rebuilds walls between the rays of a sparse fan (perception/walls.py;
perception/openings.py's docstring, "Sparse fans"): exact axes, wall lines and their corners,
walls run on to a ray, and the filled points, each as its docstring states it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from perception.walls import (_between, _corner, _extend, _fill, _line_kinds, _unit,
                              densify_views)

DIAGONALS = (45.0, 135.0)


def test_axis_unit_vectors_are_exact() -> None:
    assert _unit(90.0) == (0.0, 1.0) and _unit(0.0) == (1.0, 0.0)
    assert _unit(45.0) == pytest.approx((math.sqrt(0.5), math.sqrt(0.5)))


def test_pairs_along_a_wall_get_its_direction() -> None:
    pts = np.array([[1.0, 0.0], [1.0, 0.2], [0.8, 0.2], [0.0, 0.0]])
    assert _line_kinds(pts, (90.0, 0.0))[:2] == [90.0, 0.0]
    diag = np.array([[0.0, 0.0], [0.1, 0.1], [0.0, 0.2], [0.5, 0.9]])
    assert _line_kinds(diag, DIAGONALS)[:2] == [45.0, 135.0]
    assert _line_kinds(diag, (90.0, 0.0))[:2] == [None, None]   # a corner's two sides


def test_corners_of_two_wall_lines() -> None:
    p, q = np.array([1.0, 0.3]), np.array([0.4, 2.0])
    assert _corner(p, 90.0, q, 0.0).tolist() == [1.0, 2.0]
    assert _corner(p, 0.0, q, 90.0).tolist() == [0.4, 0.3]
    assert _corner(np.zeros(2), 45.0, np.array([2.0, 5.0]), 90.0) == pytest.approx([2.0, 2.0])
    assert _corner(np.zeros(2), 45.0, np.array([2.0, 0.0]), 135.0) == pytest.approx([1.0, 1.0])
    assert _corner(np.zeros(2), 45.0, np.array([2.0, 0.0]), 45.0) is None   # parallel


def test_between_is_strict_and_counter_clockwise() -> None:
    assert _between(0.5, 0.0, 1.0) and not _between(0.0, 0.0, 1.0)
    assert not _between(1.0, 0.0, 1.0) and not _between(-0.5, 0.0, 1.0)
    assert _between(math.pi, 3.0, -3.0)                     # across the wrap


def test_a_wall_runs_on_to_the_ray_within_reach() -> None:
    p = np.array([1.0, 0.5])
    assert _extend(p, 90.0, 0.0, 1.0).tolist() == [1.0, 0.0]
    assert _extend(p, 90.0, 0.0, 0.4) is None               # 0.5 away: beyond reach
    assert _extend(p, 90.0, math.pi, 9.0) is None           # behind the robot
    assert _extend(p, 0.0, math.pi / 2, 1.0) == pytest.approx([0.0, 0.5])
    assert _extend(p, None, 0.0, 9.0) is None
    q = np.array([2.0, 1.0])                                 # on the 45-degree line y = x - 1
    assert _extend(q, 45.0, -math.pi / 2, 3.0) == pytest.approx([0.0, -1.0])
    assert _extend(q, 45.0, -math.pi / 2, 2.5) is None      # 2.83 m along the wall
    assert _extend(q, 45.0, math.pi / 4, 9.0) is None       # parallel to the wall


def test_fill_puts_points_step_apart_without_the_ends() -> None:
    assert _fill([], 0.1).shape == (0, 2)
    assert _fill([(np.zeros(2), np.array([0.05, 0.0]))], 0.1).shape == (0, 2)
    assert _fill([(np.zeros(2), np.array([0.2, 0.0]))], 0.1) == pytest.approx(np.array([[0.1, 0.0]]))
    pts = _fill([(np.zeros(2), np.array([0.0, 0.3])), (np.ones(2), np.array([1.2, 1.0]))], 0.1)
    assert pts == pytest.approx(np.array([[0.0, 0.1], [0.0, 0.2], [1.1, 1.0]]))


def test_few_or_dense_points_are_used_as_they_are() -> None:
    angles = np.array([-90.0, 0.0, 90.0])
    ranges = np.array([1.0, 2.0, 1.0])
    dense, ahead = densify_views(angles, ranges, 0.0)
    assert dense == pytest.approx(np.array([[0.0, -1.0], [2.0, 0.0], [0.0, 1.0]]), abs=1e-12)
    assert ahead == pytest.approx(dense)
    fine = np.arange(-180.0, 180.0, 1.0)
    dense, _ = densify_views(fine, np.full(fine.size, 1.0), 10.0)
    assert len(dense) == fine.size                           # 1-degree fan: nothing added
    assert np.hypot(*dense.T) == pytest.approx(1.0)
