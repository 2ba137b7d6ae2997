"""The detectors on stored MuJoCo frames (tests/fixtures/perception/real, no rendering).

The fixtures come from make_real_frames.py; truth.json holds the simulator's ground truth
(mj_ray visibility, bearings and distances to the posts' and food's axes, the range fan and
geometry.ideal_openings at the heading snapped to 45 degrees). One render test re-renders a
place live and checks it matches the stored frames (asset or renderer drift).
"""

from __future__ import annotations

import os

import numpy as np
import pytest

from fixtures.perception.frame_store import check_identities, load_frames as _load, read_truth
from perception.pipeline import perceive
from perception.compass import axis_offset, snapped_heading, wrap_deg
from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.config.robot import RobotConfig
from tamwg_mj.sim.cameras import camera_infos
from tamwg_mj.worlds.physics import scene_spec

REAL = os.path.join(os.path.dirname(__file__), "fixtures", "perception", "real")
TRUTH: dict[str, dict] = read_truth(REAL)
MAZE = MazeConfig()
CAMS = camera_infos(RobotConfig())
SCENE = scene_spec(MAZE, RobotConfig())
# Posts: measured max 0.33 deg and 1.6% here; 0.5 deg (as in test_perception_accuracy) makes
# a 1-degree bias fail. The food, seen at two places only, keeps the looser bounds.
BEARING_TOL_DEG = 0.5
DISTANCE_TOL_REL = 0.035
FOOD_BEARING_TOL_DEG = 1.5
FOOD_DISTANCE_TOL_REL = 0.15
IDENTITY_TOL_DEG = 10.0


def load_frames(place: str) -> dict[str, np.ndarray]:
    return _load(REAL, place, CAMS)


def percept_at(place: str):
    t = TRUTH[place]
    heading = t["pose"][2]
    return perceive(load_frames(place), CAMS, np.array(t["ranges"]),
                    np.array(t["range_angles_deg"]), SCENE, axis_offset_deg=axis_offset(heading),
                    wall_dirs_deg=SCENE.wall_dirs_in_frame(snapped_heading(heading)))


def _rel(got: float, want: float) -> float:
    return abs(got - want) / want


@pytest.mark.parametrize("place", sorted(TRUTH))
def test_visible_posts_found_at_their_bearing_and_distance(place):
    p = percept_at(place)
    for colour, t in TRUTH[place]["posts"].items():
        if not t["visible"]:
            continue
        seen = p.landmark(colour)
        assert seen is not None, f"{place}: visible {colour} post missed"
        assert abs(wrap_deg(seen.bearing_deg - t["bearing_deg"])) <= BEARING_TOL_DEG, colour
        assert _rel(seen.distance_m, t["distance_m"]) <= DISTANCE_TOL_REL, colour


@pytest.mark.parametrize("place", sorted(TRUTH))
def test_no_false_identities(place):
    check_identities(place, TRUTH[place]["posts"], percept_at(place).landmarks, IDENTITY_TOL_DEG)


@pytest.mark.parametrize("place", sorted(TRUTH))
def test_food(place):
    t = TRUTH[place]["food"]
    food = percept_at(place).food
    if t["visible"]:
        assert food is not None, f"{place}: visible food missed"
        assert abs(wrap_deg(food.bearing_deg - t["bearing_deg"])) <= FOOD_BEARING_TOL_DEG
        assert _rel(food.distance_m, t["distance_m"]) <= FOOD_DISTANCE_TOL_REL
    elif not t["unobstructed"]:
        assert food is None, f"{place}: food reported behind walls"


@pytest.mark.parametrize("place", sorted(TRUTH))
def test_openings_from_the_stored_scan(place):
    t = TRUTH[place]
    p = percept_at(place)
    assert list(p.openings_deg) == t["openings_deg"]
    assert np.allclose(p.opening_clearance_m, t["opening_clearance_m"], rtol=0.05, atol=0.04)


def test_fixtures_are_small():
    total = sum(os.path.getsize(os.path.join(REAL, f)) for f in os.listdir(REAL))
    assert total < 2_000_000


@pytest.mark.render
def test_live_render_matches_the_stored_frames(world):
    place = "junction_food_left"
    t = TRUTH[place]
    world.set_food(world.maze.food_xy(t["food_arm"]))
    world.place(tuple(t["pose"]))
    live = world.render()
    world.set_food(None)
    for name, stored in load_frames(place).items():
        diff = np.abs(live[name].astype(np.int16) - stored.astype(np.int16)).max(axis=2)
        assert float((diff > 8).mean()) < 0.01, f"{name}: live frame drifted from the fixture"
        assert float(diff.mean()) < 1.0, name
