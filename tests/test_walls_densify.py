"""Walls run on into the unseen sector at an occlusion edge (perception.walls.densify): only
walls seen at three points (hand-made 64-ray fans, rendering-free)."""

from __future__ import annotations

import numpy as np
import pytest

from perception.walls import AXES, densify

ANGLES = -180.0 + 5.625 * (np.arange(64) + 0.5)     # a 64-ray fan; ray 37 at 30.94 deg
WALL_Y = 0.4                                         # a wall along y = 0.4, to the left


def _fan(on_wall: list[int], far: int) -> np.ndarray:
    """Rays ``on_wall`` hit the wall y = WALL_Y, ray ``far`` passes its end (3 m), rays 50-53
    a wall y = 2 further round (densify needs four points), the rest return nothing."""
    r = np.full(len(ANGLES), np.nan)
    r[on_wall] = WALL_Y / np.sin(np.radians(ANGLES[on_wall]))
    r[far] = 3.0
    r[50:54] = 2.0 / np.sin(np.radians(ANGLES[50:54]))
    return r


def _run_on(points: np.ndarray) -> np.ndarray:
    """The wall's points past its nearest seen end (x = 0.54), towards the far ray."""
    seen_end = WALL_Y / np.tan(np.radians(ANGLES[38]))
    return points[(np.abs(points[:, 1] - WALL_Y) < 1e-6) & (points[:, 0] > seen_end + 0.05)]


def test_a_wall_seen_at_three_points_runs_on_to_the_ray_past_its_end():
    got = _run_on(densify(ANGLES, _fan([38, 39, 40], far=37), 0.0, AXES))
    # Up to where the far ray crosses the wall's line (unknown is not free).
    assert len(got) and np.max(got[:, 0]) == pytest.approx(WALL_Y / np.tan(np.radians(ANGLES[37])))


def test_a_wall_through_two_points_only_is_not_run_on():
    # Two points lie within LINE_TOL_M of a line of some wall direction by chance (in a
    # radial maze, points on two walls meeting between the rays): no evidence to run on.
    assert len(_run_on(densify(ANGLES, _fan([38, 39], far=37), 0.0, AXES))) == 0
