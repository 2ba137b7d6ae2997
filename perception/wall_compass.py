"""The walls as a compass when the ranges are noisy: lines fitted through many scan points.

``openings.refine_axis_offset`` reads the walls' direction from three neighbouring points that
lie exactly on one line; range noise of a few centimetres breaks every such triple, and it
gives no heading. Here the heading comes from wall lines fitted through the scan points
(``perception.wall_lines``): in the frame of the believed heading the walls run along the
maze's wall directions turned by the heading's error; a vote over all turns within the walls'
period (90 degrees for an axis-aligned maze: an error up to 45 degrees is told from its
neighbour, where a grid of 45 would confuse it past 22.5), then the lines' shared direction
by total least squares with its standard error. A reading is given only when that error is
small.
"""

from __future__ import annotations

import math

import numpy as np

from perception.compass import axis_offset
from perception.numeric import pairs
from perception.openings import MAX_RANGE_M, MIN_RANGE_M, ORIENTATION_REACH_M, refine_axis_offset
from perception.wall_lines import BIN_M, MIN_LINE_POINTS, find_lines, fit_lines, rotate

COARSE_STEP_DEG = 2.0     # the vote over turns: coarse steps, ...
FINE_STEP_DEG = 0.25      # ... then fine ones around the best
MAX_SIGMA_DEG = 1.5       # give no reading when the fitted direction is less certain than this
MAX_FIT_MOVE_DEG = 3.0    # nor when the fit moves further than this from the vote


def wall_period_deg(wall_dirs_deg: tuple[float, ...]) -> float:
    """The smallest turn (deg, dividing 180) that maps the walls' directions onto themselves."""
    dirs = {round(float(d) % 180.0, 6) for d in wall_dirs_deg}
    for p in (15.0, 22.5, 30.0, 45.0, 60.0, 90.0):
        if {round((d + p) % 180.0, 6) for d in dirs} == dirs:
            return p
    return 180.0


def _scan_points(ranges: np.ndarray, angles_deg: np.ndarray) -> np.ndarray:
    r = np.asarray(ranges, dtype=float).ravel()
    a = np.asarray(angles_deg, dtype=float).ravel()
    if r.size != a.size:
        return np.zeros((0, 2))
    ok = np.isfinite(r) & np.isfinite(a) & (r > MIN_RANGE_M) & \
        (r < min(MAX_RANGE_M, ORIENTATION_REACH_M))
    t = np.radians(a[ok])
    return pairs(r[ok] * np.cos(t), r[ok] * np.sin(t))


def _scores(points: np.ndarray, devs_deg: np.ndarray, dirs_deg: tuple[float, ...]) -> np.ndarray:
    """Per turn: how tightly the points pile up across the walls' directions so turned (sum
    of squared vote counts)."""
    reach = float(np.abs(points).max()) * 1.5 + BIN_M
    nb = int(2 * reach / BIN_M) + 2
    out = np.zeros(len(devs_deg))
    for d in dirs_deg:
        t = np.radians(devs_deg + d)[:, None]
        across = -points[:, 0] * np.sin(t) + points[:, 1] * np.cos(t)
        idx = np.clip(((across + reach) / BIN_M).astype(int), 0, nb - 1)
        idx += np.arange(len(devs_deg))[:, None] * nb
        counts = np.bincount(idx.ravel(), minlength=nb * len(devs_deg)).reshape(len(devs_deg), nb)
        out += (counts.astype(float) ** 2).sum(axis=1)
    return out


def _refined(points: np.ndarray, centre: float, dirs: tuple[float, ...]) -> tuple[float, float]:
    """The best turn of the fine vote within a coarse step of ``centre``, and its score."""
    fine = centre + np.arange(-COARSE_STEP_DEG, COARSE_STEP_DEG + 1e-9, FINE_STEP_DEG)
    scores = _scores(points, fine, dirs)
    k = int(np.argmax(scores))
    return float(fine[k]), float(scores[k])


def fit_heading_correction(ranges: np.ndarray, angles_deg: np.ndarray, heading_deg: float,
                           wall_dirs_deg: tuple[float, ...]) -> float | None:
    """The correction (deg) to a believed heading that lines fitted through the scan points
    give: the walls, which run along ``wall_dirs_deg`` (world frame, mod 180), appear turned
    by the heading's error. Corrections up to half the walls' period are told apart; None
    when the walls in view do not give one to within ``MAX_SIGMA_DEG``."""
    pts = _scan_points(ranges, angles_deg)
    if len(pts) < 2 * MIN_LINE_POINTS or not wall_dirs_deg:
        return None
    believed = rotate(pts, heading_deg)          # the believed world frame
    dirs = tuple(sorted({float(d) % 180.0 for d in wall_dirs_deg}))
    half = wall_period_deg(dirs) / 2.0
    coarse = np.arange(-half, half, COARSE_STEP_DEG)
    best = float(coarse[int(np.argmax(_scores(believed, coarse, dirs)))])
    best, score = _refined(believed, best, dirs)
    if abs(best) > COARSE_STEP_DEG:
        # Clean walls pile up in a peak narrower than the coarse step, which the coarse
        # vote can fall between; with many short walls in view (a radial maze's centre)
        # a chance alignment far away then won, and the compass turned a right heading by
        # 20 degrees. So a far correction must out-vote the belief's own neighbourhood.
        near, near_score = _refined(believed, 0.0, dirs)
        if near_score >= score:
            best = near
    lines = find_lines(believed, best, dirs)
    fit = fit_lines(believed, lines, best) if lines else None
    if fit is None or fit.n_used < 2 * MIN_LINE_POINTS:
        return None
    if fit.sigma_dev_deg > MAX_SIGMA_DEG or abs(fit.dev_deg - best) > MAX_FIT_MOVE_DEG:
        return None
    # Walls turned by dev in the believed frame: the heading is off by -dev.
    return float((-fit.dev_deg + half) % (2 * half) - half)


def wall_heading_correction(ranges: np.ndarray, angles_deg: np.ndarray, heading_deg: float,
                            wall_dirs_deg: tuple[float, ...]) -> float:
    """The walls' compass: the correction (deg) to a believed heading, exact from clean wall
    pieces where there are some (``openings.refine_axis_offset``), else fitted through noisy
    points; 0 when the walls in view give none."""
    guess = axis_offset(heading_deg)
    exact = refine_axis_offset(ranges, angles_deg, guess)
    if exact is not None:
        return (exact - guess + 22.5) % 45.0 - 22.5
    fitted = fit_heading_correction(ranges, angles_deg, heading_deg, wall_dirs_deg)
    return 0.0 if fitted is None else fitted
