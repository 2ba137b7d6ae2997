"""Openings from synthetic range fans at the T-maze's places (rendering-free)."""

from __future__ import annotations

import math
import os
import zlib

import numpy as np
import pytest

from fixtures.perception import synth
from fixtures.perception.make_fixtures import PLACES
from perception.openings import detect_openings
from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.geometry import ideal_openings, maze_segments
from tamwg_mj.maze.rays import ray_distances

MAZE = MazeConfig()
SCANS = os.path.join(os.path.dirname(__file__), "fixtures", "perception", "scans.npz")
BASE = {"start": (0.0, 0.25, 90.0), "corridor": (0.0, 1.25, 90.0),
        "junction": (0.0, 2.25, 90.0), "arm": (-1.0, 2.25, 180.0),
        "arm_end": (-1.5, 2.25, 180.0)}


def _variants():
    """(pose, snapped heading): each place, 0.1 m off the centre line, 20 degrees misaligned."""
    for name, (x, y, h) in BASE.items():
        along_x = h in (0.0, 180.0)
        for off in (0.0, 0.1, -0.1):
            for mis in (0.0, 20.0, -20.0):
                px, py = (x, y + off) if along_x else (x + off, y)
                yield f"{name}{off:+.1f}{mis:+.0f}", (px, py, h + mis), h


VARIANTS = list(_variants())


def exact_openings(x: float, y: float, heading: float):
    """The exact affordances: geometry.ideal_openings (its band also counts wall corners)."""
    return ideal_openings(MAZE, x, y, heading)


def _forward_truth(pose):
    x, y, h = pose
    return float(ray_distances(maze_segments(MAZE), x, y, np.array([math.radians(h)]))[0])


@pytest.mark.parametrize("sigma", [0.0, 0.01])
@pytest.mark.parametrize("fans", [False, True])
@pytest.mark.parametrize("name,pose,snapped", VARIANTS, ids=[v[0] for v in VARIANTS])
def test_openings_exact(name, pose, snapped, sigma, fans):
    # crc32, not hash(): str hashes change from process to process (PYTHONHASHSEED), which
    # made this test draw new noise on every run.
    ranges, angles = synth.scan(MAZE, pose, sigma=sigma, seed=zlib.crc32(name.encode()) % 1000,
                                fans=fans)
    scan = detect_openings(ranges, angles)
    turns, clear = exact_openings(pose[0], pose[1], snapped)
    assert scan.openings_deg == turns
    assert np.allclose(scan.clearance_m, clear, rtol=0.05, atol=0.04)
    assert scan.forward_clearance_m == pytest.approx(_forward_truth(pose), rel=0.05, abs=0.04)
    assert abs(scan.axis_offset_deg - (pose[2] - snapped)) <= 2.0
    assert scan.flags == ()


def test_ideal_openings_sees_a_corner_inside_the_band():
    # 0.1 m off centre at the junction the 135-degree band clips the corridor corner between
    # the band's three rays: the wall end point inside the band closes that direction.
    assert 135.0 not in ideal_openings(MAZE, 0.1, 2.25, 90.0)[0]


def test_aligned_robot_matches_ideal_openings_at_its_heading():
    for pose in BASE.values():
        ranges, angles = synth.scan(MAZE, pose)
        assert detect_openings(ranges, angles).openings_deg == \
            ideal_openings(MAZE, *pose)[0]


def test_stored_fixtures():
    data = np.load(SCANS, allow_pickle=False)
    for name in PLACES:
        scan = detect_openings(data[f"{name}/ranges"], data[f"{name}/angles_deg"])
        assert scan.openings_deg == tuple(data[f"{name}/openings_deg"]), name
        assert np.allclose(scan.clearance_m, data[f"{name}/clearance_m"], rtol=0.05, atol=0.04)


def test_spikes_are_filtered():
    pose = (0.0, 2.25, 90.0)
    ranges, angles = synth.scan(MAZE, pose, sigma=0.01)
    rng = np.random.default_rng(1)
    spikes = rng.choice(len(ranges), 8, replace=False)
    ranges[spikes] = 0.05
    assert detect_openings(ranges, angles).openings_deg == ideal_openings(MAZE, *pose)[0]


def test_missing_sector_is_not_reported_open():
    pose = (0.0, 2.25, 90.0)
    ranges, angles = synth.scan(MAZE, pose)
    ranges[(angles > 45) & (angles < 135)] = np.nan    # the left arm's sector is blind
    scan = detect_openings(ranges, angles)
    assert "ranges_partial" in scan.flags
    assert 90.0 not in scan.openings_deg
    assert set(scan.openings_deg) <= set(ideal_openings(MAZE, *pose)[0])


@pytest.mark.parametrize("bad", ["nan", "negative", "empty", "mismatch", "none", "garbage"])
def test_invalid_scans_give_flags_not_exceptions(bad):
    ranges, angles = synth.scan(MAZE, (0.0, 1.25, 90.0))
    if bad == "nan":
        ranges[:] = np.nan
    elif bad == "negative":
        ranges[:] = -1.0
    elif bad == "empty":
        ranges, angles = np.array([]), np.array([])
    elif bad == "mismatch":
        angles = angles[:-5]
    elif bad == "none":
        ranges = None
    else:
        ranges = "not a scan"
    scan = detect_openings(ranges, angles)
    assert scan.flags == ("ranges_invalid",)
    assert scan.openings_deg == () and scan.forward_clearance_m == 0.0
