"""The walls as a compass and straightened noisy ranges (perception.wall_compass,
perception.wall_lines), on rendering-free synthetic scans of several mazes."""

from __future__ import annotations

import numpy as np
import pytest

from fixtures.perception import synth
from perception.openings import AXES, clean_scan, detect_openings
from perception.wall_compass import fit_heading_correction, wall_heading_correction, wall_period_deg
from perception.wall_lines import straighten_ranges
from tamwg_mj.config.loader import build
from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.geometry import ideal_openings

T_MAZE = MazeConfig()
RADIAL = build(MazeConfig, {"preset": "radial",
                            "posts": [{"name": "p", "x": 6.0, "y": 6.0, "colour": "red"}]})


def _poses(maze: MazeConfig, n: int, seed: int, clearance: float = 0.12):
    """Random poses the robot's body fits at (at least ``clearance`` from every wall)."""
    lay = maze.layout_maze
    x0, x1, y0, y1 = lay.bounds
    rng = np.random.default_rng(seed)
    ring = np.linspace(0.0, 2 * np.pi, 12, endpoint=False)
    out = []
    while len(out) < n:
        x, y = rng.uniform(x0, x1), rng.uniform(y0, y1)
        if lay.inside(x, y) and all(lay.inside(x + clearance * np.cos(q), y + clearance *
                                               np.sin(q)) for q in ring):
            out.append((x, y, float(rng.uniform(-180, 180))))
    return out, rng


def _noisy(maze, pose, rng, sigma, drop):
    r, a = synth.scan(maze, pose, n_rays=64, fans=True)
    r = r + rng.normal(0.0, sigma, r.shape) if sigma else r
    r[rng.random(r.shape) < drop] = -1.0
    return r, a


def test_wall_period():
    assert wall_period_deg((0.0, 90.0)) == 90.0
    assert wall_period_deg(T_MAZE.layout_maze.wall_directions_deg) == 90.0
    assert wall_period_deg((0.0, 45.0, 90.0, 135.0)) == 45.0
    assert wall_period_deg((30.0,)) == 180.0


@pytest.mark.parametrize("sigma,drop,rms_max,p99_max", [
    (0.0, 0.0, 0.2, 0.5), (0.02, 0.05, 0.6, 1.5), (0.05, 0.15, 1.3, 3.5)])
def test_the_fitted_compass_finds_the_heading_in_noise(sigma, drop, rms_max, p99_max):
    """Believed headings up to 40 degrees off (wheel slip over a turn) in an axis-aligned
    maze: the walls' period is 90, so errors past 22.5 are told from their neighbour."""
    poses, rng = _poses(T_MAZE, 300, seed=3)
    errs, none = [], 0
    for pose in poses:
        r, a = _noisy(T_MAZE, pose, rng, sigma, drop)
        believed = pose[2] + rng.uniform(-40.0, 40.0)
        got = fit_heading_correction(r, a, believed, (0.0, 90.0))
        if got is None:
            none += 1
            continue
        errs.append((believed + got - pose[2] + 180.0) % 360.0 - 180.0)
    e = np.abs(np.array(errs))
    assert none <= 0.05 * len(poses)
    assert np.sqrt((e ** 2).mean()) <= rms_max and np.percentile(e, 99) <= p99_max, \
        (np.sqrt((e ** 2).mean()), np.percentile(e, 99), e.max())


def test_the_compass_on_a_radial_maze_with_diagonal_walls():
    dirs = RADIAL.layout_maze.wall_directions_deg
    assert wall_period_deg(dirs) == 45.0
    poses, rng = _poses(RADIAL, 150, seed=4)
    errs = []
    for pose in poses:
        r, a = _noisy(RADIAL, pose, rng, 0.02, 0.05)
        believed = pose[2] + rng.uniform(-15.0, 15.0)
        got = fit_heading_correction(r, a, believed, dirs)
        if got is not None:
            errs.append((believed + got - pose[2] + 180.0) % 360.0 - 180.0)
    e = np.abs(np.array(errs))
    assert len(e) >= 0.8 * len(poses) and np.percentile(e, 95) <= 2.0, np.percentile(e, 95)


def test_at_the_radial_centre_a_right_heading_is_not_turned_by_a_chance_alignment():
    """Clean ranges on the radial maze's centre: many short walls in view, too few for the
    exact compass, and a coarse vote that falls between the true peak's narrow sides once let
    a chance alignment 20 degrees away win (a robot on an O'Keefe probe was sent down the
    wrong arm). Every believed heading within 1.5 degrees comes back within 1 degree."""
    dirs = RADIAL.layout_maze.wall_directions_deg
    cx, cy = 0.0, (RADIAL.layout_maze.bounds[2] + RADIAL.layout_maze.bounds[3]) / 2
    rng = np.random.default_rng(7)
    errs = []
    for _ in range(300):
        x, y = cx + rng.uniform(-0.15, 0.15), cy + rng.uniform(-0.15, 0.15)
        h = 45.0 * int(rng.integers(-3, 5)) + rng.uniform(-2.0, 2.0)
        r, a = synth.scan(RADIAL, (x, y, h), n_rays=64, fans=True)
        believed = h + rng.uniform(-1.5, 1.5)
        got = wall_heading_correction(r, a, believed, dirs)
        errs.append(abs((believed + got - h + 180.0) % 360.0 - 180.0))
    assert max(errs) <= 1.0, max(errs)


def test_clean_walls_keep_the_exact_compass_and_too_few_points_give_none():
    pose = (0.0, 1.25, 93.0)
    r, a = synth.scan(T_MAZE, pose, n_rays=64, fans=True)
    assert wall_heading_correction(r, a, 90.0, (0.0, 90.0)) == pytest.approx(3.0, abs=0.05)
    few = np.full_like(r, -1.0)
    few[:5] = r[:5]
    assert fit_heading_correction(few, a, 90.0, (0.0, 90.0)) is None
    assert wall_heading_correction(few, a, 90.0, (0.0, 90.0)) == 0.0


def _frame_dirs(heading: float) -> tuple[float, ...]:
    """The T-maze's wall directions in the snapped frame of ``heading``."""
    snapped = heading - ((heading + 22.5) % 45.0 - 22.5)
    return AXES if round(snapped) % 90 == 0 else (45.0, 135.0)


def test_clean_scans_are_not_straightened():
    for pose in _poses(T_MAZE, 40, seed=5)[0]:
        r, a = synth.scan(T_MAZE, pose, n_rays=64, fans=True)
        ang, filt = clean_scan(r, a)
        offset = (pose[2] + 22.5) % 45.0 - 22.5
        out = straighten_ranges(ang, filt, offset, _frame_dirs(pose[2]))
        assert np.array_equal(out, filt, equal_nan=True)


def test_noisy_points_move_onto_their_walls():
    rng = np.random.default_rng(8)
    before, after = [], []
    for pose in _poses(T_MAZE, 40, seed=7)[0]:
        clean, a = synth.scan(T_MAZE, pose, n_rays=64, fans=True)
        _, truth = clean_scan(clean, a)
        r, _ = _noisy(T_MAZE, pose, rng, 0.05, 0.0)
        ang, filt = clean_scan(r, a)
        out = straighten_ranges(ang, filt, (pose[2] + 22.5) % 45.0 - 22.5, _frame_dirs(pose[2]))
        ok = np.isfinite(filt) & np.isfinite(truth)
        before.append(np.abs(filt - truth)[ok])
        after.append(np.abs(out - truth)[ok])
    b, a_ = np.concatenate(before), np.concatenate(after)
    assert np.median(a_) <= 0.5 * np.median(b), (np.median(b), np.median(a_))


def _exact_rate(straighten: bool, monkeypatch, n: int = 300) -> float:
    import perception.openings as openings
    if not straighten:
        monkeypatch.setattr(openings, "straighten_scan", lambda scan, r, d: r)
    poses, rng = _poses(T_MAZE, n, seed=6)
    hits = 0
    for x, y, _ in poses:
        snapped = 90.0 * rng.integers(0, 4)
        heading = snapped + rng.normal(0.0, 1.0)
        r, a = _noisy(T_MAZE, (x, y, heading), rng, 0.05, 0.15)
        got = detect_openings(r, a, heading - snapped).openings_deg
        hits += set(got) == set(ideal_openings(T_MAZE, x, y, snapped)[0])
    monkeypatch.undo()
    return hits / n


def test_straightened_ranges_halve_the_openings_noise_gets_wrong(monkeypatch):
    """5 cm range noise, 15% dropouts: noisy points in the robot-wide bands hide openings;
    moved onto their walls, most of them come back (measured 0.50 -> 0.70 exact)."""
    raw = _exact_rate(False, monkeypatch)
    straight = _exact_rate(True, monkeypatch)
    assert straight >= 0.62 and straight - raw >= 0.12, (raw, straight)


def test_the_cheap_clean_check_tells_clean_scans_from_noisy_ones():
    """straighten_ranges skips fitting on clean scans (it runs at every decision)."""
    from perception.wall_lines import _clean
    poses, rng = _poses(T_MAZE, 60, seed=11)
    for sigma, clean in ((0.0, True), (0.002, False), (0.05, False)):
        for pose in poses:
            r, a = _noisy(T_MAZE, pose, rng, sigma, 0.0)
            ang, filt = clean_scan(r, a)
            ok = np.isfinite(filt)
            t = np.radians(ang[ok])
            assert _clean(np.column_stack([filt[ok] * np.cos(t), filt[ok] * np.sin(t)])) == clean
