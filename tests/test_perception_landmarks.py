"""Landmark and food detection on synthetic (rendering-free) frames."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fixtures.perception import synth
from fixtures.perception.measure import sample_errors
from perception.camera import bearing_to_u, default_cameras, u_to_bearing_deg
from perception.detect import collect_blobs
from perception.pipeline import perceive
from perception.compass import wrap_deg
from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.config.robot import RobotConfig
from tamwg_mj.worlds.physics import scene_spec

MAZE = MazeConfig()
SCENE = scene_spec(MAZE, RobotConfig())
CAMS = default_cameras()
POSE = (0.0, 1.25, 90.0)


def _post(bearing: float, distance: float, colour: str = "red", pose=POSE,
          radius: float = 0.1, height: float = 1.2) -> synth.Cylinder:
    x, y = synth.place(pose, bearing, distance)
    return synth.Cylinder(x, y, radius, height, synth.rgb255(colour))


def _see(objects, pose=POSE, supersample: int = 1, cams=CAMS):
    frames = synth.render_rig(cams, pose, objects, MAZE, supersample)
    return perceive(frames, cams, None, None, SCENE)


def test_pixel_bearing_sign_and_inverse():
    front = CAMS[0]
    assert u_to_bearing_deg(front, front.cx) == pytest.approx(0.0)
    assert u_to_bearing_deg(front, front.width) == pytest.approx(-front.hfov_deg / 2)  # right = CW
    assert u_to_bearing_deg(front, 0) == pytest.approx(front.hfov_deg / 2)
    assert bearing_to_u(front, u_to_bearing_deg(front, 37.3)) == pytest.approx(37.3)


def _outside_cases():
    """(bearing, distance) pairs whose post stands outside the maze and its walls."""
    cases = []
    for bearing in (0.0, 25.0, -40.0, 75.0, -100.0, 130.0, -150.0):
        for distance in (0.8, 1.6, 2.5, 4.0):
            post = _post(bearing, distance)
            if not MAZE.layout_maze.inside(post.x, post.y, margin=-(post.radius + MAZE.wall_thickness)):
                cases.append((bearing, distance))
    return cases


@pytest.mark.parametrize("bearing,distance", _outside_cases())
def test_post_bearing_and_distance(bearing, distance):
    post = _post(bearing, distance)
    p = _see([post])
    seen = p.landmark("red")
    assert seen is not None, p
    assert abs(wrap_deg(seen.bearing_deg - bearing)) <= 1.0
    assert abs(seen.distance_m - distance) / distance <= 0.08
    assert 0 < seen.confidence <= 1


def test_antialiased_edges_are_subpixel():
    p = _see([_post(12.0, 3.5)], supersample=3)
    seen = p.landmark("red")
    assert abs(seen.bearing_deg - 12.0) <= 0.3
    assert abs(seen.distance_m - 3.5) / 3.5 <= 0.04


@pytest.mark.parametrize("seam", [CAMS[0].hfov_deg / 2, -CAMS[0].hfov_deg / 2])
@pytest.mark.parametrize("shift", [-0.8, 0.0, 0.8])
def test_post_split_at_a_seam_is_reported_once(seam, shift):
    objects = [_post(seam + shift, 2.0)]
    frames = synth.render_rig(CAMS, POSE, objects, MAZE)
    if shift == 0.0:   # straddles the seam: both neighbouring cameras see a part
        assert len({b.camera for b in collect_blobs(frames, CAMS, ("red",))}) == 2
    p = perceive(frames, CAMS, None, None, SCENE)
    assert [s.name for s in p.landmarks] == ["red"]
    assert abs(p.landmarks[0].bearing_deg - (seam + shift)) <= 1.0
    assert abs(p.landmarks[0].distance_m - 2.0) / 2.0 <= 0.08


def test_maze_posts_seen_with_the_right_identity():
    x, y, h = POSE
    p = _see(synth.maze_objects(MAZE))
    assert sorted(s.name for s in p.landmarks) == ["blue", "red", "yellow"]
    for post in MAZE.posts:
        s = p.landmark(post.colour)
        b = wrap_deg(math.degrees(math.atan2(post.y - y, post.x - x)) - h)
        assert abs(s.bearing_deg - b) <= 1.0


@pytest.mark.parametrize("rgb", [(255, 128, 0), (128, 0, 255), (255, 0, 60), (200, 200, 200)])
def test_unknown_hue_is_never_a_landmark(rgb):
    odd = synth.Cylinder(*synth.place(POSE, 10.0, 2.0), 0.1, 1.2, rgb)
    p = _see([odd])
    assert p.landmarks == () and p.food is None


def test_wrong_shape_blob_is_rejected():
    # A squat red drum: the right hue, but not a post of the known size.
    drum = synth.Cylinder(*synth.place(POSE, 0.0, 2.0), 0.5, 0.4, synth.rgb255("red"))
    assert _see([drum]).landmark("red") is None
    tall_wide = synth.Cylinder(*synth.place(POSE, 0.0, 3.0), 0.4, 1.2, synth.rgb255("red"))
    assert _see([tall_wide]).landmark("red") is None


def test_two_posts_of_one_colour_are_ambiguous():
    p = _see([_post(20.0, 2.0), _post(-30.0, 3.0)])
    assert p.landmark("red") is None
    assert "landmark_ambiguous:red" in p.flags


def test_invisible_post_is_absent():
    p = _see([_post(175.0, 2.0)])   # in the 40-degree blind spot behind
    assert p.landmarks == ()


def test_food_at_the_arm_end():
    food = synth.maze_objects(MAZE, "left")[-1:]
    for pose in [(0.0, 2.25, 90.0), (-1.0, 2.25, 180.0), (-0.6, 2.3, 170.0), (0.1, 2.2, 110.0)]:
        p = _see(food, pose)
        fx, fy = MAZE.food_xy("left")
        d = math.hypot(fx - pose[0], fy - pose[1])
        b = wrap_deg(math.degrees(math.atan2(fy - pose[1], fx - pose[0])) - pose[2])
        assert p.food is not None
        assert abs(wrap_deg(p.food.bearing_deg - b)) <= 1.5
        assert abs(p.food.distance_m - d) / d <= 0.12
        assert p.landmarks == ()


def test_food_is_not_a_post_and_posts_are_not_food():
    p = _see(synth.maze_objects(MAZE, "left"), (0.0, 2.25, 90.0))
    assert p.food is not None and "green" not in {s.name for s in p.landmarks}
    assert len(p.landmarks) == 3


def test_random_scenes_meet_the_accuracy_targets():
    err = sample_errors(20, seed=7)
    b, d = np.asarray(err.bearing_deg), np.asarray(err.distance_rel)
    assert err.wrong_identity == 0
    assert err.missed <= max(1, int(0.02 * err.visible))
    assert np.median(b) <= 1.5 and np.percentile(b, 95) <= 4.0
    assert np.median(d) <= 0.05 and np.percentile(d, 95) <= 0.15


def test_larger_frames_also_work():
    cams = default_cameras(320, 240)
    p = _see([_post(-33.0, 3.0)], cams=cams)
    s = p.landmark("red")
    assert abs(s.bearing_deg + 33.0) <= 0.5 and abs(s.distance_m - 3.0) / 3.0 <= 0.05
