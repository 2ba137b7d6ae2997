"""perceive(): bad inputs degrade to flagged partial percepts, never exceptions."""

from __future__ import annotations

import os

import numpy as np
import pytest

from fixtures.perception import synth
from perception.camera import default_cameras
from perception.percept import Percept
from perception.pipeline import perceive
from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.config.robot import RobotConfig
from tamwg_mj.worlds.physics import scene_spec

MAZE = MazeConfig()
SCENE = scene_spec(MAZE, RobotConfig())
CAMS = default_cameras()
POSE = (0.0, 2.25, 90.0)
FRAMES = os.path.join(os.path.dirname(__file__), "fixtures", "perception", "junction_frames.npz")


@pytest.fixture(scope="module")
def frames():
    return synth.render_rig(CAMS, POSE, synth.maze_objects(MAZE, "left"), MAZE)


@pytest.fixture(scope="module")
def scan():
    return synth.scan(MAZE, POSE, sigma=0.01)


def test_full_percept_at_the_junction(frames, scan):
    p = perceive(frames, CAMS, *scan, SCENE)
    assert p.flags == ()
    assert sorted(s.name for s in p.landmarks) == ["blue", "red", "yellow"]
    assert p.food is not None and abs(p.food.bearing_deg - 90.0) < 1.5
    assert p.openings_deg == (-90.0, 90.0, 180.0)
    assert p.forward_clearance_m == pytest.approx(0.25, abs=0.03)


def test_stored_frames_fixture(scan):
    data = np.load(FRAMES, allow_pickle=False)
    p = perceive({c.name: data[c.name] for c in CAMS}, CAMS, *scan, SCENE)
    assert sorted(s.name for s in p.landmarks) == ["blue", "red", "yellow"] and p.food is not None


def test_frames_as_a_sequence(frames, scan):
    p = perceive([frames[c.name] for c in CAMS], CAMS, *scan, SCENE)
    assert len(p.landmarks) == 3


def test_no_images(scan):
    p = perceive(None, CAMS, *scan, SCENE)
    assert p.flags == ("no_images",) and p.landmarks == () and p.food is None
    assert p.openings_deg == (-90.0, 90.0, 180.0)


def _broken(frames, kind, name="cam_left"):
    out = dict(frames)
    img = out[name]
    if kind == "black":
        out[name] = np.zeros_like(img)
    elif kind == "noise":
        out[name] = np.random.default_rng(0).integers(0, 256, img.shape, dtype=np.uint8)
    elif kind == "missing":
        del out[name]
    elif kind == "none":
        out[name] = None
    elif kind == "shape":
        out[name] = img[:50]
    elif kind == "dtype":
        out[name] = img.astype(np.float32)
    return out


@pytest.mark.parametrize("kind,flag", [("black", "black_frame"), ("noise", "noise_frame"),
                                       ("missing", "camera_missing"), ("none", "camera_missing"),
                                       ("shape", "bad_frame"), ("dtype", "bad_frame")])
def test_bad_frame_is_flagged_and_skipped(frames, scan, kind, flag):
    p = perceive(_broken(frames, kind), CAMS, *scan, SCENE)
    assert f"{flag}:cam_left" in p.flags
    # The left camera saw the red post and the food; the others still deliver.
    assert p.landmark("red") is None and p.food is None
    assert p.landmark("blue") is not None
    assert p.openings_deg == (-90.0, 90.0, 180.0)


def test_every_camera_bad(frames, scan):
    broken = {c.name: np.zeros((c.height, c.width, 3), np.uint8) for c in CAMS}
    p = perceive(broken, CAMS, *scan, SCENE)
    assert {f"black_frame:{c.name}" for c in CAMS} <= set(p.flags) and p.landmarks == ()


@pytest.mark.parametrize("kind,flag", [("nan", "ranges_invalid"), ("negative", "ranges_invalid"),
                                       ("some_nan", "ranges_partial"),
                                       ("some_negative", "ranges_partial"),
                                       ("none", "ranges_invalid")])
def test_bad_ranges_are_flagged(frames, scan, kind, flag):
    ranges, angles = scan[0].copy(), scan[1]
    if kind == "nan":
        ranges[:] = np.nan
    elif kind == "negative":
        ranges[:] = -1.0
    elif kind == "some_nan":
        ranges[::7] = np.nan
    elif kind == "some_negative":
        ranges[100:140] = -1.0
    else:
        ranges = None
    p = perceive(frames, CAMS, ranges, angles, SCENE)
    assert flag in p.flags and len(p.landmarks) == 3
    if flag == "ranges_invalid":
        assert p.openings_deg == () and p.forward_clearance_m == 0.0


@pytest.mark.parametrize("images", [{"cam_front": "junk"}, [None, None], 42, "frames"])
def test_garbage_degrades_to_a_flagged_partial_percept(images, scan):
    """Unusable images give no sightings and a flag, while the good scan still gives the
    junction's openings; an unusable scan gives no openings and 'ranges_invalid'."""
    clean = perceive(None, CAMS, *scan, SCENE)
    p = perceive(images, CAMS, *scan, SCENE)
    assert p.landmarks == () and p.food is None and p.flags
    assert p.openings_deg == clean.openings_deg == (-90.0, 90.0, 180.0)
    blind = perceive(images, CAMS, object(), [1, 2], SCENE)
    assert blind.openings_deg == () and blind.landmarks == ()
    assert any(f.startswith("ranges_") for f in blind.flags), blind.flags


def test_water_is_seen_in_its_own_colour_only_when_looked_for(scan):
    """A rat with a thirst drive looks for water (cyan) as for food: the two sightings stay
    apart, each at its own bearing."""
    from perception.colour import WATER_COLOUR

    wx, wy = MAZE.food_xy("right")
    objs = synth.maze_objects(MAZE, "left") + [
        synth.Cylinder(wx, wy, MAZE.food_radius, MAZE.food_height, synth.rgb255(WATER_COLOUR))]
    frames = synth.render_rig(CAMS, POSE, objs, MAZE)
    thirsty = perceive(frames, CAMS, *scan, scene_spec(MAZE, RobotConfig(), water=True))
    assert thirsty.food is not None and abs(thirsty.food.bearing_deg - 90.0) < 1.5
    assert thirsty.water is not None and abs(thirsty.water.bearing_deg + 90.0) < 1.5
    assert thirsty.water.distance_m == pytest.approx(1.5, rel=0.1)
    assert perceive(frames, CAMS, *scan, SCENE).water is None     # no thirst: not looked for


def test_frames_that_are_views_give_the_same_percept_and_no_new_compiled_version(frames, scan):
    # Channels reversed twice, or a crop of a wider buffer: the same pixels, other layouts.
    from perception.compiled import kernels

    kern = kernels()
    before = {name: len(getattr(kern, name).signatures)
              for name in ("frame_stats", "colour_labels", "blob_measures", "label_boxes")}
    seq = [frames[c.name] for c in CAMS]
    wide = [np.concatenate([f, f], axis=1) for f in seq]
    views = [[np.ascontiguousarray(f[..., ::-1])[..., ::-1] for f in seq],
             [w[:, :f.shape[1]] for w, f in zip(wide, seq)]]
    expected = perceive(seq, CAMS, *scan, SCENE)
    for view in views:
        assert not any(v.flags.c_contiguous for v in view)
        assert perceive(view, CAMS, *scan, SCENE) == expected
    after = {name: len(getattr(kern, name).signatures) for name in before}
    assert after == before
