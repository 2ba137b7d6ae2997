"""Openings from the range fan: which of the eight turns lead into free corridor.

Rule (``tamwg_mj.geometry.ideal_openings`` applies it to the exact walls): a direction is open when a robot-wide band
along it (|lateral offset| < ROBOT_RADIUS, ahead of the robot's centre) holds no scan point
closer than OPENING_DEPTH; its clearance is the nearest such point's distance along it.

Convention for a misaligned robot: the maze's walls are axis-aligned, so the scan reveals the
robot's heading offset from the maze axes. Turns are decided along the directions the robot
will snap to - its heading rounded to the nearest 45 degrees, plus each multiple of 45 - and
reported as those multiples (0 = along the snapped heading, +90 = its left, 180 = back). For
an aligned robot this is exactly ``ideal_openings`` at the robot's pose. The forward clearance,
by contrast, is measured along the robot's actual heading (what it will drive into now).

Sparse fans: the band test runs against the axis-aligned walls rebuilt between the rays
(``perception.walls.densify``), so a wall corner between two rays still closes a band.

Robustness: NaN, non-positive (-1 = no hit) and absurd readings are dropped, so are spikes
(readings far short of the circular median of a few neighbouring rays), and a direction whose sector has too few valid
rays is not reported open (unknown is not free).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from perception.ahead import Visible, _bands, scan_clearances, stretches_along
from perception.compass import TURNS_DEG, turn_index
from perception.compiled import kernels
from perception.numeric import ahead_by, pairs
from perception.wall_lines import straighten_scan
from perception.walls import AXES, densify_scan, snapped_scan

# A direction is open when a robot-wide band along it is free for at least this far: 0.9
# corridor widths, so that in any corridor only its two ways are open (the sides and the
# diagonals close within it) while a junction's arms open before its far wall closes ahead.
DEPTH_PER_WIDTH = 0.9
OPENING_DEPTH = 0.45        # for the default 0.5 m corridor


def opening_depth(corridor_width_m: float) -> float:
    """The free depth that makes a direction an opening, in a maze of this corridor width."""
    return DEPTH_PER_WIDTH * corridor_width_m
# Half the width of that band: the robot's footprint radius unless the caller gives its own.
ROBOT_RADIUS = 0.11

MIN_RANGE_M = 0.02
MAX_RANGE_M = 20.0
MEDIAN_HALF_WINDOW = 2      # rays either side in the median filter
SECTOR_HALF_DEG = 12.0      # rays this close to a direction vouch for it (>= 4 of a 64-ray fan)
SECTOR_MIN_VALID = 0.5      # fraction of those that must be valid (one lost ray is tolerated)
ORIENTATION_REACH_M = 3.0  # far points are sparse; near walls decide the orientation
SPIKE_ABS_M = 0.05          # a reading further than this (+ SPIKE_REL of the median) from
SPIKE_REL = 0.1             # its neighbours' median is a spike
PARTIAL_FRACTION = 0.02     # more invalid rays than this flags the scan as partial
FORWARD_REACH_DEG = 8.0     # rays this close to straight ahead give the forward range
WALL_PAIR_MAX_M = 0.3       # neighbouring scan points this close may lie on one wall
COMPASS_AGREE_DEG = 0.3     # wall pieces within this of their median agree ...
COMPASS_MIN_AGREE = 6       # ... and this many must, for the walls to give a heading
AHEAD_FILL_M = 0.04         # spacing of the wall points the look ahead fills in


@dataclass(frozen=True)
class OpeningScan:
    """Openings decided from one scan."""

    openings_deg: tuple[float, ...]
    clearance_m: tuple[float, ...]
    forward_clearance_m: float
    axis_offset_deg: float          # robot heading minus the snapped heading
    flags: tuple[str, ...] = ()
    ahead: tuple = ()               # per opening: perception.ahead stretches


def clean_scan(ranges: np.ndarray, angles_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sorted angles (deg) and ranges, NaN where a reading is unusable or a spike."""
    angles, filt, _ = _clean_scan(ranges, angles_deg)
    return angles.copy(), filt


def _clean_scan(ranges: np.ndarray, angles_deg: np.ndarray,
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``clean_scan`` and the order that sorts the rays by angle (the angles and the order
    are the fan's cached arrays: read-only)."""
    a, order = _fan_order(np.asarray(angles_deg, dtype=float).ravel().tobytes())
    r = np.asarray(ranges, dtype=float).ravel()[order]
    kern = kernels()
    if kern is not None:
        return a, kern.spike_filter(r, MIN_RANGE_M, MAX_RANGE_M, MEDIAN_HALF_WINDOW,
                                    SPIKE_ABS_M, SPIKE_REL), order
    return a, _spike_filter_numpy(r), order


def _spike_filter_numpy(r: np.ndarray) -> np.ndarray:
    """``_clean_scan``'s readings from the ranges sorted by angle (the kernel's reference)."""
    r = np.where(np.isfinite(r) & (r > MIN_RANGE_M) & (r < MAX_RANGE_M), r, np.nan)
    # Each reading with its neighbours either side (circular, as np.roll would give them).
    med = _nanmedian_rows(r[_window_index(r.size)].T)
    # Readings near their neighbours' median keep their exact value (walls stay straight,
    # which densify() relies on); outliers (spikes) are dropped, not smoothed into walls.
    # Only short outliers: a long reading between short ones is a ray through a gap, and
    # far walls seen at a grazing angle change range fast from ray to ray.
    spike = med - r > SPIKE_ABS_M + SPIKE_REL * med
    return np.where(np.isnan(r) | spike, np.nan, r)


@functools.lru_cache(maxsize=8)
def _fan_order(angles_raw: bytes) -> tuple[np.ndarray, np.ndarray]:
    """A fan's angles (float64 bytes) wrapped to [-180, 180) and sorted, and the order that
    sorts them; cached: a fan's rays keep their angles from scan to scan."""
    a = (np.frombuffer(angles_raw) + 180.0) % 360.0 - 180.0
    order = np.argsort(a)
    a = a[order]
    a.flags.writeable = False
    order.flags.writeable = False
    return a, order


@functools.lru_cache(maxsize=8)
def _window_index(n: int) -> np.ndarray:
    """(n, 2k + 1) indices of each ray's median window, wrapping round the fan (k =
    MEDIAN_HALF_WINDOW); cached: a fan's size never changes."""
    k = MEDIAN_HALF_WINDOW
    idx = (np.arange(n)[:, None] + np.arange(-k, k + 1)[None, :]) % max(n, 1)
    idx.flags.writeable = False
    return idx


def _nanmedian_rows(stack: np.ndarray) -> np.ndarray:
    """``np.nanmedian(stack, axis=0)`` (NaN where a column is all NaN), without its per-call
    overhead on a few short rows."""
    s = np.sort(stack, axis=0)                      # NaN sort last
    n = np.isfinite(stack).sum(axis=0)
    cols = np.arange(stack.shape[1])
    lo = s[np.maximum((n - 1) // 2, 0), cols]
    hi = s[np.maximum(n // 2, 0), cols]
    with np.errstate(invalid="ignore"):
        med = np.where(n % 2 == 1, lo, (lo + hi) / 2)
    return np.where(n > 0, med, np.nan)


def axis_offset_deg(points: np.ndarray, weights: np.ndarray) -> float:
    """The robot's heading offset from the nearest maze axis direction, in [-22.5, 22.5) deg.

    Walls are axis-aligned: rotated by the right angle, scan points pile up on few x and y
    values. The score is the sum of squared (length-weighted) histogram counts.
    """
    near = np.hypot(points[:, 0], points[:, 1]) < ORIENTATION_REACH_M
    points, weights = points[near], weights[near]
    if len(points) < 20:
        return 0.0

    def scores(omegas_deg: np.ndarray) -> np.ndarray:
        om = np.radians(omegas_deg)[:, None]
        c, s = np.cos(om), np.sin(om)
        xr = points[:, 0] * c + points[:, 1] * s
        yr = -points[:, 0] * s + points[:, 1] * c
        bins = 0.02
        reach = float(np.abs(points).max()) * 1.5 + bins
        nb = int(2 * reach / bins) + 2
        out = np.zeros(len(omegas_deg))
        for coord in (xr, yr):
            idx = np.clip(((coord + reach) / bins).astype(int), 0, nb - 1)
            idx += np.arange(len(omegas_deg))[:, None] * nb
            counts = np.bincount(idx.ravel(), np.broadcast_to(weights, idx.shape).ravel(),
                                 minlength=nb * len(omegas_deg))
            out += (counts.reshape(len(omegas_deg), nb) ** 2).sum(axis=1)
        return out

    coarse = np.arange(-45.0, 45.0, 2.0)
    best = coarse[int(np.argmax(scores(coarse)))]
    fine = best + np.arange(-2.0, 2.01, 0.2)
    omega = float(fine[int(np.argmax(scores(fine)))])
    # Walls appear at -offset (mod 90); snap to the nearest multiple of 45 degrees.
    return float((-omega + 22.5) % 45.0 - 22.5)


def refine_axis_offset(ranges: np.ndarray, angles_deg: np.ndarray, guess_deg: float,
                       span_deg: float = 6.0) -> float | None:
    """The robot's heading offset from the walls' directions (in [-22.5, 22.5) deg), within
    ``span_deg`` of a guess (odometry's): the walls, seen as lines, give the robot's
    orientation as a compass would. Three neighbouring scan points that lie on one straight
    wall give its direction exactly; the estimate is the length-weighted median of those
    directions (walls run along multiples of 45 degrees). None when too few wall pieces are in
    view, or they do not agree (noisy ranges)."""
    r = np.asarray(ranges, dtype=float).ravel()
    a = np.asarray(angles_deg, dtype=float).ravel()
    if r.size != a.size or r.size < 3:
        return None
    order = _fan_order(a.tobytes())[1]              # by (a + 180.0) % 360.0 - 180.0
    a, r = a[order], r[order]
    kern = kernels()
    if kern is not None:
        return _refine_compiled(kern, a, r, guess_deg, span_deg)
    # No spike filter: a spike breaks the three points' line, so it is never used.
    ok = np.isfinite(r) & (r > MIN_RANGE_M) & (r < MAX_RANGE_M)
    rad = np.radians(a[ok])
    pts = pairs(r[ok] * np.cos(rad), r[ok] * np.sin(rad))
    if len(pts) < 3:
        return None
    nxt = ahead_by(pts, 1)
    d1 = nxt - pts                                   # point i -> i+1
    d2 = ahead_by(pts, 2) - nxt
    a1, a2 = np.arctan2(d1[:, 1], d1[:, 0]), np.arctan2(d2[:, 1], d2[:, 0])
    l1, l2 = np.hypot(*d1.T), np.hypot(*d2.T)
    turn = np.exp(1j * (a2 - a1))                    # its angle: np.angle's arctan2
    straight = np.abs(np.arctan2(turn.imag, turn.real)) < np.radians(0.5)
    short = (l1 < WALL_PAIR_MAX_M) & (l2 < WALL_PAIR_MAX_M) & (l1 > 1e-4)
    near = np.hypot(pts[:, 0], pts[:, 1]) < ORIENTATION_REACH_M
    use = straight & short & near
    if not use.any():
        return None
    # A wall along world direction W appears at W - heading; its offset from the grid of 45.
    off = (-np.degrees(a1[use]) + 22.5) % 45.0 - 22.5
    dev = (off - guess_deg + 22.5) % 45.0 - 22.5
    keep = np.abs(dev) <= span_deg
    if not keep.any():
        return None
    return _agreed_offset(dev[keep], l1[use][keep], guess_deg)


def _agreed_offset(dev: np.ndarray, w: np.ndarray, guess_deg: float) -> float | None:
    """The wall pieces' weighted median offset from the guess, as the heading offset; None
    unless several pieces agree (noisy ranges break that: no reading)."""
    order = dev.argsort()
    cum = w[order].cumsum()
    median = float(dev[order][int(np.searchsorted(cum, cum[-1] / 2))])
    if np.count_nonzero(np.abs(dev - median) <= COMPASS_AGREE_DEG) < COMPASS_MIN_AGREE:
        return None
    return float((guess_deg + median + 22.5) % 45.0 - 22.5)


_STRAIGHT_RAD = float(np.radians(0.5))


def _refine_compiled(kern, a: np.ndarray, r: np.ndarray, guess_deg: float,
                     span_deg: float) -> float | None:
    """``refine_axis_offset`` on the sorted fan, its mask and fold work in compiled loops
    (``perception._compass_kernels``); numpy's own calls, on arrays laid out as above, for
    the rest."""
    rad, rr = kern.fan_usable(a, r, MIN_RANGE_M, MAX_RANGE_M)
    if rr.size < 3:
        return None
    pts, d1, d2 = kern.fan_steps(rr, np.cos(rad), np.sin(rad))
    a1, a2 = np.arctan2(d1[:, 1], d1[:, 0]), np.arctan2(d2[:, 1], d2[:, 0])
    turn = np.exp(1j * (a2 - a1))
    dev, w = kern.wall_votes(np.arctan2(turn.imag, turn.real), a1, np.hypot(*d1.T),
                             np.hypot(*d2.T), np.hypot(pts[:, 0], pts[:, 1]), _STRAIGHT_RAD,
                             WALL_PAIR_MAX_M, ORIENTATION_REACH_M, float(guess_deg),
                             float(span_deg))
    return _agreed_offset(dev, w, guess_deg) if dev.size else None


_ORIGIN = np.zeros((1, 2))


def band_clearance(points: np.ndarray, direction_rad: float,
                   half_width: float = ROBOT_RADIUS) -> float:
    """Distance along a direction to the nearest scan point inside the robot-wide band."""
    return float(band_clearances(points, [direction_rad], [half_width])[0])


def band_clearances(points: np.ndarray, directions_rad: list[float],
                    half_widths: list[float]) -> np.ndarray:
    """``band_clearance`` along several directions at once (the same arithmetic, one pass)."""
    kern = kernels()
    # (the kernel has no bounds checks: N x 2 points and one width a direction only)
    if kern is not None and points.ndim == 2 and points.shape[1] == 2 \
            and len(half_widths) == len(directions_rad):
        # (from the origin: point - 0.0 is the point, and ry * ux - rx * uy is this lat)
        near = kern.band_table(points, _ORIGIN,
                               np.array([math.cos(d) for d in directions_rad]),
                               np.array([math.sin(d) for d in directions_rad]),
                               np.asarray(half_widths, dtype=float), False)[0]
        return np.where(np.isfinite(near), near, MAX_RANGE_M)
    ux = np.array([math.cos(d) for d in directions_rad])[:, None]
    uy = np.array([math.sin(d) for d in directions_rad])[:, None]
    px, py = points[:, 0], points[:, 1]
    fwd = px * ux + py * uy
    lat = -px * uy + py * ux
    block = fwd > 0
    block &= np.abs(lat) < np.asarray(half_widths, dtype=float)[:, None]
    near = np.minimum.reduce(fwd, axis=1, where=block, initial=np.inf)
    return np.where(np.isfinite(near), near, MAX_RANGE_M)


def _sectors_valid(angles: np.ndarray, valid: np.ndarray, directions_deg: list[float],
                   ) -> np.ndarray:
    """Per direction: do the rays within SECTOR_HALF_DEG of it exist, and enough of them
    valid (SECTOR_MIN_VALID)?"""
    kern = kernels()
    if kern is not None:
        return kern.sectors_valid(angles, valid, np.asarray(directions_deg, dtype=float),
                                  SECTOR_HALF_DEG, SECTOR_MIN_VALID)
    d = np.asarray(directions_deg, dtype=float)[:, None]
    near = np.abs((angles - d + 180.0) % 360.0 - 180.0) <= SECTOR_HALF_DEG
    n_near = np.add.reduce(near, axis=1)               # (ndarray.sum, minus its wrapper)
    # as valid[near].mean(): count / n (where there are rays: the others are not valid)
    share = np.divide(np.add.reduce(near & valid, axis=1), n_near, out=np.zeros(len(d)),
                      where=n_near > 0)
    return (n_near > 0) & (share >= SECTOR_MIN_VALID)


def _forward(angles: np.ndarray, ranges: np.ndarray) -> float:
    """Range straight ahead: interpolated between the nearest valid rays either side (a
    sparse fan may have none within a few degrees), else the nearest; 0 when none is within
    FORWARD_REACH_DEG."""
    ok = np.isfinite(ranges) & (np.abs(angles) <= FORWARD_REACH_DEG)
    if not ok.any():
        return 0.0
    a, r = angles[ok], ranges[ok]
    if a.min() <= 0.0 <= a.max():
        return float(np.interp(0.0, a, r))
    return float(r[int(np.argmin(np.abs(a)))])


# Each turn's direction index (the order of TURNS_DEG).
_TURN_KS = [turn_index(turn) for turn in TURNS_DEG]


def detect_openings(ranges: np.ndarray | None, angles_deg: np.ndarray | None,
                    axis_offset: float | None = None, *, half_width: float = ROBOT_RADIUS,
                    wall_dirs_deg: tuple[float, ...] = AXES,
                    depth: float = OPENING_DEPTH) -> OpeningScan:
    """Openings, their clearances and the forward clearance from one range fan.

    ``axis_offset`` (deg, heading minus snapped heading) skips estimating it from the scan.
    Never raises on bad data: an unusable scan gives no openings and the flag 'ranges_invalid'.
    """
    try:
        r = np.asarray(ranges, dtype=float).ravel()
        a_in = np.asarray(angles_deg, dtype=float).ravel()
        if ranges is None or angles_deg is None or r.size == 0 or r.size != a_in.size \
                or not np.isfinite(a_in).all():
            raise ValueError("unusable scan")
    except (TypeError, ValueError):
        return OpeningScan((), (), 0.0, 0.0, ("ranges_invalid",))
    angles, filt, by_angle = _clean_scan(r, a_in)
    valid = np.isfinite(filt)
    if np.count_nonzero(valid) < 3:
        return OpeningScan((), (), 0.0, 0.0, ("ranges_invalid",))
    # (count / size is the bool mean numpy takes, without its wrapper)
    flags = ("ranges_partial",) if (1.0 - np.count_nonzero(valid) / valid.size) > PARTIAL_FRACTION \
        else ()
    if axis_offset is None:
        rad = np.radians(angles[valid])
        points = pairs(filt[valid] * np.cos(rad), filt[valid] * np.sin(rad))
        offset = axis_offset_deg(points, filt[valid])
    else:
        offset = float(axis_offset)
    # Noisy readings onto the walls they hit (clean scans are left as they are): noise
    # across a wall would otherwise poke into the bands tested below.
    scan = snapped_scan(angles, filt, offset)
    straight = straighten_scan(scan, filt, wall_dirs_deg)
    if straight is not filt:
        filt, scan = straight, snapped_scan(angles, straight, offset)
    # Band tests against the walls rebuilt between the rays, not just the sparse points.
    dense, seen = densify_scan(scan, angles, offset, wall_dirs_deg, ahead_step_m=AHEAD_FILL_M)
    depths, widths = _bands(depth, half_width, 0)
    directions = [turn - offset for turn in TURNS_DEG]
    sector_ok = _sectors_valid(angles, valid, directions)
    bands = band_clearances(dense, [math.radians(d) for d in directions], widths[_TURN_KS])
    turns, clear = [], []
    for turn, k, ok, c in zip(TURNS_DEG, _TURN_KS, sector_ok, bands.tolist()):
        if ok and c >= depths[k]:
            turns.append(180.0 if turn == -180.0 else float(turn))
            clear.append(c)
    order = sorted(range(len(turns)), key=turns.__getitem__)     # distinct: as np.argsort
    turns_out = tuple(turns[i] for i in order)
    clear_out = tuple(clear[i] for i in order)
    # Ahead (``seen``), walls are not run on into unseen sectors and a coarser fill is
    # enough for bands a robot wide (perception.walls.densify_views).
    clearances = scan_clearances(seen, offset)
    # What was seen: every usable reading, the short ones the spike filter drops included
    # (a ray that stopped short saw no further, whatever stopped it).
    raw = r[by_angle]
    visible = Visible(angles, np.where(np.isfinite(raw) & (raw > MIN_RANGE_M)
                                       & (raw < MAX_RANGE_M), raw, np.nan))
    # The way back is judged only when it is the one way (the model turns back only then).
    judged = [t for t in turns_out if t != 180.0] or list(turns_out)
    ahead = tuple(stretches_along(clearances, t, band_clearance(seen, math.radians(t - offset),
                                                                half_width), half_width, depth,
                                  visible=visible, offset_deg=offset) if t in judged else ()
                  for t in turns_out)
    return OpeningScan(turns_out, clear_out, _forward(angles, filt), offset, flags, ahead)
