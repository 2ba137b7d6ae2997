"""Perception's stated rules at their edges: the angle conventions (perception/compass.py),
the pinhole geometry (camera.py), hue identity (colour.py), frame checks (frames.py), the
distance cues (landmarks.py) and the opening test's bands and depths (openings.py, ahead.py;
docs/model.md, "Openings scale with the corridor"). Rendering-free.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from perception import compass
from perception.ahead import direction_depths, direction_half_widths, masks
from perception.camera import (bearing_to_u, default_cameras, pinhole_camera, tan_elevation,
                               u_to_bearing_deg)
from perception.colour import COLOURS, HUE_TOL_DEG, classify, hue_distance_deg, nominal_hue_deg
from perception.frames import BLACK_MAX, frame_problem
from perception.landmarks import CylinderSpec, estimate, plausible_food, plausible_post
from perception.openings import (MAX_RANGE_M, _forward, _nanmedian_rows, band_clearance,
                                 clean_scan, opening_depth)
from perception.wall_compass import wall_period_deg


# --- Angles: one home for the conventions --------------------------------------------------
@pytest.mark.parametrize("angle, wrapped", [(180.0, -180.0), (-180.0, -180.0), (179.9, 179.9),
                                            (540.0, -180.0), (-190.0, 170.0), (0.0, 0.0)])
def test_wrap_is_to_minus_180_inclusive_180_exclusive(angle: float, wrapped: float) -> None:
    assert compass.wrap_deg(angle) == pytest.approx(wrapped)


@pytest.mark.parametrize("turn, snapped, k, rel", [
    (0.0, 0, 0, 0), (22.0, 0, 0, 0), (23.0, 45, 1, 1), (-67.0, -45, 7, -1), (-68.0, -90, 6, -2),
    (170.0, 180, 4, 4), (-170.0, 180, 4, 4), (135.0, 135, 3, 3), (-135.0, -135, 5, -3),
    (360.0, 0, 0, 0)])
def test_turn_snapping(turn: float, snapped: int, k: int, rel: int) -> None:
    assert compass.snap_turn(turn) == snapped
    assert compass.turn_index(turn) == k
    assert compass.relative_index(turn) == rel


def test_headings_and_directions() -> None:
    assert [compass.heading_index(h) for h in (0, 44, 46, 90, 181, 337, 359, -44)] == \
        [0, 1, 1, 2, 4, 7, 0, 7]
    assert compass.direction_to_heading(10) == 90.0 and compass.direction_to_heading(-1) == 315.0
    assert compass.absolute_direction(7, 90) == 1 and compass.absolute_direction(0, 180) == 4
    assert compass.absolute_direction(1, -135) == 6
    assert compass.snapped_heading(100.0) == 90.0 and compass.axis_offset(100.0) == 10.0
    assert compass.axis_offset(-30.0) == pytest.approx(15.0)
    assert compass.heading_vector(90.0) == pytest.approx((0.0, 1.0))
    assert compass.heading_vector(225.0) == pytest.approx((-math.sqrt(0.5), -math.sqrt(0.5)))


# --- Pinhole geometry ------------------------------------------------------------------------
def test_pinhole_focal_length_and_bearings() -> None:
    cam = pinhole_camera("c", 30.0, hfov_deg=90.0, width=160, height=120)
    assert (cam.fx, cam.fy, cam.cx, cam.cy) == (pytest.approx(80.0), pytest.approx(80.0), 80, 60)
    assert u_to_bearing_deg(cam, 80.0) == pytest.approx(30.0)          # the optical axis
    assert u_to_bearing_deg(cam, 160.0) == pytest.approx(30.0 - 45.0)  # right edge: clockwise
    assert u_to_bearing_deg(cam, 0.0) == pytest.approx(75.0)
    assert bearing_to_u(cam, u_to_bearing_deg(cam, 123.4)) == pytest.approx(123.4)
    # Elevation of the ray through (u, v): ((cy - v) / fy) / sqrt(1 + x^2).
    assert tan_elevation(cam, 80.0, 20.0) == pytest.approx(0.5)
    assert tan_elevation(cam, 160.0, 20.0) == pytest.approx(0.5 / math.sqrt(2.0))


def test_default_rig_covers_320_degrees() -> None:
    cams = default_cameras()
    assert [c.name for c in cams] == ["cam_front", "cam_left", "cam_right"]
    assert [c.yaw_deg for c in cams] == pytest.approx([0.0, 320 / 3, -320 / 3])
    assert all(c.hfov_deg == pytest.approx(320 / 3) and c.height_m == 0.10 for c in cams)


# --- Hue identity ----------------------------------------------------------------------------
def test_palette_hues_and_wrapped_distance() -> None:
    hues = {c: nominal_hue_deg(c) for c in COLOURS}
    assert hues["red"] == 0.0 and hues["green"] == pytest.approx(120.0)
    assert hues["rose"] == pytest.approx(330.0)
    assert float(hue_distance_deg(350.0, "red")) == pytest.approx(10.0)
    assert float(hue_distance_deg(10.0, "rose")) == pytest.approx(40.0)


def _pixel(hue_deg: float, sat: int = 255, val: int = 255) -> np.ndarray:
    import colorsys
    r, g, b = colorsys.hsv_to_rgb(hue_deg / 360.0, sat / 255.0, val / 255.0)
    return np.array([[[round(r * 255), round(g * 255), round(b * 255)]]], dtype=np.uint8)


@pytest.mark.parametrize("hue, label", [(240.0, 2), (240.0 + HUE_TOL_DEG, 2),
                                        (240.0 + HUE_TOL_DEG + 4, 0), (120.0, 1), (0.0, 0)])
def test_a_hue_belongs_to_a_colour_within_the_tolerance(hue: float, label: int) -> None:
    frame = classify(_pixel(hue), ("green", "blue"))
    assert int(frame.label[0, 0]) == label and int(frame.hue_label[0, 0]) == label


def test_grey_and_dark_pixels_have_no_hard_label() -> None:
    colours = ("blue",)
    assert int(classify(_pixel(240.0, sat=100), colours).label[0, 0]) == 0     # < SAT_MIN
    assert int(classify(_pixel(240.0, sat=100), colours).hue_label[0, 0]) == 1
    assert int(classify(_pixel(240.0, val=50), colours).label[0, 0]) == 0      # < VAL_MIN
    assert int(classify(_pixel(240.0, sat=140, val=70), colours).label[0, 0]) == 1


# --- Frame checks ------------------------------------------------------------------------------
def test_frame_problems() -> None:
    cam = pinhole_camera("c", 0.0, width=8, height=6)
    assert frame_problem(None, cam) == "camera_missing"
    assert frame_problem(np.zeros((6, 8, 3), np.float32), cam) == "bad_frame"
    assert frame_problem(np.zeros((6, 8), np.uint8), cam) == "bad_frame"
    assert frame_problem(np.zeros((6, 8, 4), np.uint8), cam) == "bad_frame"
    assert frame_problem(np.zeros((8, 6, 3), np.uint8), cam) == "bad_frame"
    assert frame_problem(np.full((6, 8, 3), BLACK_MAX - 1, np.uint8), cam) == "black_frame"
    assert frame_problem(np.full((6, 8, 3), BLACK_MAX, np.uint8), cam) is None
    checker = np.zeros((6, 8, 3), np.uint8)
    checker[::4, :] = 255                   # every other sampled row bright: mean diff 127
    assert frame_problem(checker, cam) == "noise_frame"


# --- Distance cues -----------------------------------------------------------------------------
def test_plausible_shapes() -> None:
    from types import SimpleNamespace as C
    post = dict(fill=0.6, cut_hi=False, cut_lo=False, width_px=5.0)
    assert plausible_post(C(**post, height_px=6.0)) and not plausible_post(C(**post, height_px=5.9))
    assert not plausible_post(C(**{**post, "fill": 0.59}, height_px=20.0))
    assert plausible_post(C(**{**post, "cut_lo": True}, height_px=3.0))
    assert not plausible_post(C(**{**post, "cut_hi": True}, height_px=2.9))
    food = dict(fill=0.6, cut_hi=False, cut_lo=False, width_px=10.0)
    assert plausible_food(C(**food, height_px=3.0)) and plausible_food(C(**food, height_px=32.0))
    assert not plausible_food(C(**food, height_px=2.9)) and not plausible_food(C(**food, height_px=32.1))
    assert not plausible_food(C(**{**food, "width_px": 0.5}, height_px=1.9))
    assert plausible_food(C(**{**food, "cut_hi": True}, height_px=2.0))


def test_width_and_edge_cues_agree_on_a_true_cylinder() -> None:
    # A post of radius 0.05 m whose top is 0.2 m above the camera, 1.5 m away, dead ahead.
    from perception.fusion import Candidate
    r, d, rise, fx = 0.05, 1.5, 0.2, 80.0
    half = math.degrees(math.asin(r / d))
    cols = np.linspace(half, -half, 7)
    top = np.full(7, rise / (d - r))
    c = Candidate("red", (), half, -half, False, False, cols, top, -top, 2 * fx * r / d, 20.0,
                  1.0, fx)
    est = estimate(c, CylinderSpec(r, rise + 0.1, 0.1), top_edge=True)
    assert est is not None and est.bearing_deg == pytest.approx(0.0)
    assert est.distance_m == pytest.approx(d, rel=1e-6)
    # Two cues: confidence 1 - rel / 0.2, not cut, not narrowed.
    assert 0 < est.rel_sigma < 0.2 and est.confidence == pytest.approx(1 - est.rel_sigma / 0.2)
    cut = estimate(Candidate("red", (), half, -half, True, False, cols, top, -top, fx * r / d,
                             20.0, 1.0, fx), CylinderSpec(r, rise + 0.1, 0.1), top_edge=True)
    assert cut is not None and cut.distance_m == pytest.approx(d, rel=1e-6)
    assert cut.bearing_deg == pytest.approx(0.0, abs=1e-6)   # half a width inside the true edge
    assert cut.confidence == pytest.approx(0.6 * (1 - cut.rel_sigma / 0.2))


# --- The opening test -------------------------------------------------------------------------
def test_depth_and_width_scale_with_the_corridor_and_the_diagonals() -> None:
    assert opening_depth(0.5) == pytest.approx(0.45) and opening_depth(1.0) == pytest.approx(0.9)
    d = direction_depths(0.45)
    assert d[0] == d[2] == d[4] == 0.45 and d[1] == d[7] == pytest.approx(0.45 * math.sqrt(2))
    w = direction_half_widths(0.1, heading_k=1)           # heading diagonal: the axes are
    assert w[0] == pytest.approx(0.15) and w[1] == 0.1
    bits = masks(np.array([[0.45, 0.6, 0.44, 0, 0, 0, 0, 0.64]]), d)
    assert int(bits[0]) == 0b10000001               # 0.6 < 0.636 <= 0.64 on the diagonals
    assert int(masks(np.array([[0, 0.64, 0, 0, 0, 0, 0, 0]]), d)[0]) == 0b10


def test_band_clearance_counts_points_ahead_inside_the_band() -> None:
    pts = np.array([[1.0, 0.05], [0.5, 0.2], [-0.3, 0.0], [2.0, -0.1]])
    assert band_clearance(pts, 0.0, 0.11) == pytest.approx(1.0)
    assert band_clearance(pts, 0.0, 0.21) == pytest.approx(0.5)
    assert band_clearance(pts, math.pi, 0.11) == pytest.approx(0.3)
    assert band_clearance(pts, math.pi / 2, 0.11) == MAX_RANGE_M


def test_forward_range_interpolates_straight_ahead() -> None:
    a = np.array([-10.0, -4.0, 2.0, 9.0])
    assert _forward(a, np.array([9.0, 1.0, 2.0, 9.0])) == pytest.approx(1.0 + 4 / 6)
    assert _forward(a, np.array([9.0, np.nan, 2.0, 9.0])) == pytest.approx(2.0)   # one side only
    assert _forward(np.array([-9.0, 9.0]), np.array([1.0, 1.0])) == 0.0           # none within 8


def test_nanmedian_rows_is_nanmedian() -> None:
    rng = np.random.default_rng(0)
    stack = rng.random((5, 40))
    stack[rng.random((5, 40)) < 0.3] = np.nan
    stack[:, 0] = np.nan
    with np.errstate(all="ignore"), pytest.warns(RuntimeWarning):
        expected = np.nanmedian(stack, axis=0)
    assert np.allclose(_nanmedian_rows(stack), expected, equal_nan=True)


def test_clean_scan_drops_bad_readings_and_short_spikes_only() -> None:
    angles = np.arange(-180.0, 180.0, 10.0)
    ranges = np.full(angles.size, 1.0)
    ranges[3], ranges[8], ranges[12], ranges[20] = 0.5, np.nan, 0.02, 2.5   # spike, NaN, too close, gap
    ranges[25] = 1.0 - 0.149                               # within 0.05 + 0.1 x median: kept
    a, r = clean_scan(ranges, angles + 360.0)
    assert a == pytest.approx(angles)
    assert np.isnan(r[[3, 8, 12]]).all() and r[20] == 2.5 and r[25] == pytest.approx(0.851)
    assert np.isfinite(np.delete(r, [3, 8, 12])).all()


def test_wall_period_of_axis_and_diagonal_mazes() -> None:
    assert wall_period_deg((90.0, 0.0)) == 90.0
    assert wall_period_deg((0.0, 45.0, 90.0, 135.0)) == 45.0
    assert wall_period_deg((0.0, 60.0, 120.0)) == 60.0
    assert wall_period_deg((0.0, 10.0)) == 180.0
