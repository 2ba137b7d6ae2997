"""Fusing camera blobs into objects (perception/fusion.py, detect.py, blobs.py) and the walls'
compass (wall_compass.py, openings.refine_axis_offset; docs/model.md, "The body"): the rules
their docstrings state, on hand-made blobs, frames and synthetic range scans.
"""

from __future__ import annotations

import numpy as np
import pytest

from perception import colour
from perception.blobs import Blob, blobs_of_colour
from perception.camera import pinhole_camera
from perception.detect import _uncut_at_seams
from perception.fusion import SEAM_TOL_DEG, fuse
from perception.openings import refine_axis_offset
from perception.wall_compass import fit_heading_correction, wall_heading_correction
from perception.walls import AXES
from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.geometry import maze_segments
from tamwg_mj.maze.rays import ray_distances


def blob(camera: str, hi: float, lo: float, cut_hi: bool = False, cut_lo: bool = False,
         colour_name: str = "red", width: float = 10.0, height: float = 20.0) -> Blob:
    cols = np.linspace(hi, lo, 3)
    return Blob(camera, colour_name, hi, lo, cut_hi, cut_lo, cols, np.full(3, 0.1),
                np.full(3, -0.1), width, height, 0.9, 80.0)


# --- Fusion ---------------------------------------------------------------------------------
def test_parts_across_a_seam_are_one_object_with_the_outer_edges() -> None:
    (c,) = fuse([blob("front", 10.0, 0.0, cut_hi=True), blob("left", 20.0, 10.0, cut_lo=True)])
    assert (c.bearing_hi_deg, c.bearing_lo_deg) == (20.0, 0.0)
    assert (c.cut_hi, c.cut_lo) == (False, False)          # the outer edges are true ones
    assert c.width_px == 20.0 and list(c.col_bearing_deg) == sorted(c.col_bearing_deg)


def test_the_outer_parts_cuts_are_kept() -> None:
    (c,) = fuse([blob("front", 10.0, 0.0, cut_hi=True, cut_lo=True),
                 blob("left", 20.0, 10.0, cut_hi=True, cut_lo=True)])
    assert c.cut_hi is True and c.cut_lo is True


def test_two_patches_in_one_camera_are_two_objects() -> None:
    assert len(fuse([blob("front", 10.0, 0.0), blob("front", 0.5, -5.0)])) == 2


def test_parts_of_two_cameras_meet_within_the_seam_tolerance() -> None:
    assert len(fuse([blob("front", 10.0, 0.0), blob("left", 20.0, 10.0)])) == 1   # touching
    cut = [blob("front", 10.0, 0.0, cut_hi=True), blob("left", 20.0, 10.0 + SEAM_TOL_DEG,
                                                        cut_lo=True)]
    assert len(fuse(cut)) == 1                              # a gap at the seam, both cut there
    uncut = [blob("front", 10.0, 0.0), blob("left", 20.0, 10.0 + SEAM_TOL_DEG)]
    assert len(fuse(uncut)) == 2                            # a gap, and true edges: two objects
    far = [blob("front", 10.0, 0.0, cut_hi=True), blob("left", 20.0, 11.6, cut_lo=True)]
    assert len(fuse(far)) == 2


def test_colours_are_never_fused_together() -> None:
    out = fuse([blob("front", 10.0, 0.0), blob("left", 20.0, 5.0, colour_name="blue")])
    assert sorted(c.colour for c in out) == ["blue", "red"]


def test_a_cut_at_a_covered_seam_is_a_true_edge() -> None:
    (c,) = fuse([blob("front", 53.0, 40.0, cut_hi=True, cut_lo=True)])
    u = _uncut_at_seams(c, [53.2], 0.5)
    assert (u.cut_hi, u.cut_lo) == (False, True)
    u = _uncut_at_seams(c, [40.4, 53.0], 0.5)
    assert (u.cut_hi, u.cut_lo) == (False, False)
    assert _uncut_at_seams(c, [40.5], 0.5) is c            # 0.5 off: not within the tolerance
    (d,) = fuse([blob("front", 53.0, 40.0)])
    assert _uncut_at_seams(d, [53.0, 40.0], 0.5) is d      # nothing cut: nothing to uncut


# --- Blobs and hue lookups -------------------------------------------------------------------
def test_a_blob_needs_three_pixels() -> None:
    cam = pinhole_camera("c", 0.0, width=16, height=12)
    img = np.full((12, 16, 3), 128, np.uint8)
    img[5, 5:8] = (255, 0, 0)                               # 3 px: a blob
    img[9, 12:14] = (255, 0, 0)                             # 2 px: noise
    frame = colour.classify(img, ("red",))
    (b,) = blobs_of_colour(frame, cam, "red")
    assert b.fill == 1.0 and b.height_px == 1.0 and not (b.cut_hi or b.cut_lo)


def test_a_blob_at_the_top_or_bottom_border_has_no_edge_there() -> None:
    cam = pinhole_camera("c", 0.0, width=16, height=12)
    img = np.full((12, 16, 3), 128, np.uint8)
    img[0:3, 2:5] = (255, 0, 0)
    img[9:12, 10:13] = (255, 0, 0)
    top, bottom = sorted(blobs_of_colour(colour.classify(img, ("red",)), cam, "red"),
                         key=lambda b: -b.col_top_tan[np.isfinite(b.col_top_tan)].size)
    assert np.isnan(bottom.col_top_tan).all() or np.isnan(top.col_top_tan).all()
    by_row = {bool(np.isnan(b.col_top_tan).all()): b for b in (top, bottom)}
    assert np.isfinite(by_row[True].col_bottom_tan).all()      # the top one: its bottom seen
    assert np.isnan(by_row[False].col_bottom_tan).all()        # the bottom one: cut there


def test_a_new_palette_builds_its_lookup(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(colour, "_LUT_CACHE", {})           # as on a first frame
    img = np.array([[[0, 0, 255], [255, 0, 0], [0, 255, 0]]], np.uint8)
    frame = colour.classify(img, ("green", "blue"))
    assert frame.label[0].tolist() == [2, 0, 1]
    lut = colour._LUT_CACHE[("green", "blue")]
    hue = np.arange(180) * 2
    assert set(hue[lut[:180] == 2]) == set(range(228, 253, 2))   # 240 +- 12 degrees
    assert set(hue[lut[:180] == 1]) == set(range(108, 133, 2))


# --- The walls' compass --------------------------------------------------------------------------
MAZE = MazeConfig()
SEGMENTS = maze_segments(MAZE)
ANGLES = np.arange(-180.0, 180.0, 360.0 / 64)


def scan(x: float, y: float, heading: float, noise: float = 0.0, seed: int = 0) -> np.ndarray:
    r = ray_distances(SEGMENTS, x, y, np.radians(heading + ANGLES))
    return r + np.random.default_rng(seed).normal(0.0, noise, r.size) if noise else r


@pytest.mark.parametrize("error", [-7.0, 0.0, 4.0])
def test_clean_walls_give_the_heading_error_exactly(error: float) -> None:
    true = 93.0
    corr = wall_heading_correction(scan(0.0, 1.25, true), ANGLES, true + error, AXES)
    assert corr == pytest.approx(-error, abs=1e-6)


def test_noisy_walls_give_it_from_fitted_lines() -> None:
    true, error = 91.0, 5.0
    r = scan(0.0, 1.25, true, noise=0.02, seed=1)
    assert refine_axis_offset(r, ANGLES, 6.0) is None           # no exact triple in the noise
    corr = wall_heading_correction(r, ANGLES, true + error, AXES)
    assert corr == pytest.approx(-error, abs=0.7)
    assert fit_heading_correction(r, ANGLES, true + error, AXES) == corr


def test_no_walls_in_view_no_correction() -> None:
    assert fit_heading_correction(np.ones(3), ANGLES[:4], 90.0, AXES) is None   # sizes differ
    far = np.full(ANGLES.size, np.inf)
    assert wall_heading_correction(far, ANGLES, 90.0, AXES) == 0.0
    assert fit_heading_correction(far, ANGLES, 90.0, AXES) is None


def test_openings_carry_the_stretches_ahead_of_each_way_on() -> None:
    from perception.compass import turn_index
    from perception.openings import detect_openings
    r = scan(0.0, 2.25, 90.0)                               # the T's junction, facing north
    out = detect_openings(r, ANGLES, 0.0)
    assert out.openings_deg == (-90.0, 90.0, 180.0) and len(out.ahead) == 3
    arms = dict(zip(out.openings_deg, out.ahead))
    assert arms[180.0] == ()                                # the way back: not judged here
    for turn in (-90.0, 90.0):
        st = arms[turn]
        assert st and st[0].start_m == 0.0 and all(a.end_m == b.start_m for a, b in zip(st, st[1:]))
        # Masks in the heading's frame: the arm's own direction is open all along it.
        assert 1.0 < st[-1].end_m <= 2.0 + 1e-9
        assert st[0].open_mask == 0b1010100 and st[0].open_mask & (1 << turn_index(turn))
    corridor = detect_openings(scan(0.0, 1.25, 90.0), ANGLES, 0.0)
    assert corridor.openings_deg == (0.0, 180.0) and corridor.ahead[1] == ()
    assert corridor.ahead[0][0].open_mask == 0b10001        # ahead and back only


def test_the_exact_offset_is_found_across_the_45_degree_wrap() -> None:
    true = 90.0 + 21.0                                     # 21 degrees off the grid
    r = scan(0.0, 1.25, true)
    assert refine_axis_offset(r, ANGLES, 21.0) == pytest.approx(21.0, abs=1e-6)
    # A guess of -21 is 3 degrees from 21 on the 45-degree grid: within the span, found.
    assert refine_axis_offset(r, ANGLES, -21.0) == pytest.approx(21.0, abs=1e-6)
    assert refine_axis_offset(r, ANGLES, -21.0, span_deg=2.9) is None
    assert refine_axis_offset(r, ANGLES, 15.0) == pytest.approx(21.0, abs=1e-6)   # 6: inclusive
    assert refine_axis_offset(r[:2], ANGLES[:2], 0.0) is None
