"""Exact maze geometry: the ideal percept the kinematic world and the benchmarks rely on."""

import math

import numpy as np
import pytest

from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.geometry import ideal_percept, maze_segments
from tamwg_mj.maze.rays import ray_distances

MAZE = MazeConfig()


@pytest.mark.parametrize("pose,turns", [
    ((0.0, 0.25, 90.0), (0.0,)),                 # start: the south wall behind
    ((0.0, 1.25, 90.0), (0.0, 180.0)),           # base corridor
    ((0.0, 2.25, 90.0), (-90.0, 90.0, 180.0)),   # junction
    ((-1.0, 2.25, 180.0), (0.0, 180.0)),         # left arm
    ((-1.5, 2.25, 180.0), (180.0,)),             # left arm end
    ((1.5, 2.25, 0.0), (180.0,)),                # right arm end
])
def test_ideal_openings(pose, turns):
    assert ideal_percept(MAZE, pose, None).openings_deg == turns


def test_ray_distances_hit_walls():
    segs = maze_segments(MAZE)
    d = ray_distances(segs, 0.0, 1.0, np.radians([0.0, 90.0, 180.0, 270.0]))
    assert d == pytest.approx([0.25, 1.5, 0.25, 1.0])


def test_food_visible_down_the_arm_not_round_the_corner():
    food = MAZE.food_xy("left")
    assert ideal_percept(MAZE, (0.0, 2.25, 90.0), food).food.bearing_deg == pytest.approx(90.0)
    assert ideal_percept(MAZE, (0.0, 1.25, 90.0), food).food is None
    behind = ideal_percept(MAZE, (-1.0, 2.25, 0.0), food)      # in the 40-degree blind spot
    assert behind.food is None


def test_landmark_bearings_and_distances():
    p = ideal_percept(MAZE, (0.0, 0.25, 90.0), None)
    red = p.landmark("red")
    post = MAZE.posts[0]
    assert red.distance_m == pytest.approx(math.hypot(post.x, post.y - 0.25))
    assert red.bearing_deg == pytest.approx(math.degrees(math.atan2(post.y - 0.25, post.x)) - 90)
