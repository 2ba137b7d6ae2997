"""Straight walls through noisy scan points: lines found by a vote, fitted by least squares.

The maze's walls run along a few known directions (``wall_dirs_deg``, mod 180, in the robot's
snapped frame). Near such a direction the points of one wall share one coordinate across it,
so candidate wall lines are found by a vote over that coordinate (a Hough transform restricted
to the walls' directions), strongest first, each point on one line at most. Their points,
pooled in one frame, are fitted with one shared direction by total least squares, trimmed of
points further off their line than the noise explains (a robust, MAD-based estimate of it).

Two uses: the walls as a compass (``perception.wall_compass``) and noisy range readings
moved onto the wall they hit (``straighten_ranges``), so that range noise does not poke into
the bands the opening detector tests.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from perception.numeric import median, pairs
from perception.walls import snapped_scan

BIN_M = 0.05              # vote bins across a wall (range noise up to ~5 cm)
MIN_LINE_POINTS = 6       # a wall line needs this many points ...
MIN_LINE_LENGTH_M = 0.4   # ... spread this far along it
INLIER_M = 0.12           # points this close to a voted line belong to it (before trimming)
TRIM_ROUNDS = 4           # fit, drop the points off their line, fit again
TRIM_SIGMAS = 2.5         # ... off by more than this many noise sigmas
MIN_TRIM_M = 0.005        # ... or this (clean ranges: a corner's points off a wall)
NOISY_M = 0.01            # ranges noisier than this are straightened onto their walls
CLEAN_M = 0.0005          # neighbouring points this close to collinear: a clean scan, left as is
MIN_INCIDENCE = 0.25      # ... by rays meeting the wall at least this steeply (sin of angle)
MAX_TURN_DEG = 3.0        # ... when the walls run within this of where the heading says
MAX_LINE_TILT_DEG = 10.0  # ... onto lines whose own points run this close to their direction
MIN_ELONGATION = 2.5      # ... and spread this many times further along than across


def rotate(points: np.ndarray, deg: float) -> np.ndarray:
    """The points turned counter-clockwise by ``deg``."""
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return pairs(points[:, 0] * c - points[:, 1] * s, points[:, 0] * s + points[:, 1] * c)


def _best_line(across: np.ndarray, along: np.ndarray, free: np.ndarray) -> np.ndarray | None:
    """The free points of the strongest candidate line ``across = const``: the vote's peak,
    re-centred on its members' median; None when no line has enough points far enough along."""
    idx_free = np.flatnonzero(free)
    if len(idx_free) < MIN_LINE_POINTS:
        return None
    c = across[idx_free]
    lo = float(c.min())
    counts = np.bincount(((c - lo) / BIN_M).astype(int))
    # Count each bin with its neighbours (a line's points straddle bin edges).
    smooth = counts + np.concatenate([[0], counts[:-1]]) + np.concatenate([counts[1:], [0]])
    for b in np.argsort(-smooth, kind="stable")[:4]:
        if smooth[b] < MIN_LINE_POINTS:
            break
        near = np.abs(c - (lo + (b + 0.5) * BIN_M)) <= INLIER_M
        if near.sum() < MIN_LINE_POINTS:
            continue
        members = idx_free[np.abs(c - median(c[near])) <= INLIER_M]
        if len(members) >= MIN_LINE_POINTS and np.ptp(along[members]) >= MIN_LINE_LENGTH_M:
            return members
    return None


def find_lines(snapped: np.ndarray, dev_deg: float, dirs_deg: tuple[float, ...]
               ) -> list[tuple[float, np.ndarray]]:
    """(direction, point indices) of the wall lines along ``dirs_deg`` turned by ``dev_deg``,
    strongest first; each point on one line at most (a point near the robot projects close to
    lines of every direction)."""
    frames = [rotate(snapped, -(d + dev_deg)) for d in dirs_deg]
    free = np.ones(len(snapped), dtype=bool)
    out = []
    while True:
        found = [(_best_line(q[:, 1], q[:, 0], free), d) for q, d in zip(frames, dirs_deg)]
        found = [(m, d) for m, d in found if m is not None]
        if not found:
            return out
        members, d = max(found, key=lambda f: len(f[0]))
        out.append((d, members))
        free[members] = False


@dataclass(frozen=True)
class LineFit:
    """Wall lines fitted with one shared direction."""

    dev_deg: float                       # the walls' turn from ``dirs_deg``
    sigma_m: float                       # noise across the walls (robust estimate)
    sigma_dev_deg: float                 # standard error of ``dev_deg``
    lines: tuple[tuple[float, np.ndarray, np.ndarray, float], ...]  # dir, indices, kept, across
    n_used: int


def fit_lines(snapped: np.ndarray, lines: list[tuple[float, np.ndarray]], dev_deg: float,
              fit_direction: bool = True) -> LineFit | None:
    """Fit the found lines (one shared direction unless ``fit_direction`` is False), trimmed."""
    dev, sigma_m, spread = dev_deg, INLIER_M, 1e-6
    keep = [np.ones(len(m), dtype=bool) for _, m in lines]
    centres = [0.0] * len(lines)
    for _ in range(TRIM_ROUNDS):
        if fit_direction:
            pooled = [rotate(snapped[m[k]], -(d + dev)) for (d, m), k in zip(lines, keep)
                      if k.sum() >= 2]
            if not pooled:
                return None
            p = np.concatenate([q - q.mean(axis=0) for q in pooled])
            w, v = np.linalg.eigh(p.T @ p)
            tilt = math.degrees(math.atan2(v[1, 1], v[0, 1]))
            dev += (tilt + 90.0) % 180.0 - 90.0
            spread = math.sqrt(max(float(w[1]), 1e-12))
        resid = []
        for i, ((d, m), k) in enumerate(zip(lines, keep)):
            y = rotate(snapped[m], -(d + dev))[:, 1]
            centres[i] = median(y[k] if k.any() else y)
            resid.append(y - centres[i])
        used = np.concatenate(keep)
        sigma_m = max(1.4826 * median(np.abs(np.concatenate(resid)[used])), 1e-4)
        keep = [np.abs(r) <= max(TRIM_SIGMAS * sigma_m, MIN_TRIM_M) for r in resid]
    n_used = int(sum(int(k.sum()) for k in keep))
    return LineFit(dev, sigma_m, math.degrees(sigma_m / spread),
                   tuple((d, m, k, c) for (d, m), k, c in zip(lines, keep, centres)), n_used)


def _clean(points: np.ndarray) -> bool:
    """Cheap test before any fitting (this runs at every decision): on clean ranges most
    neighbouring triples of scan points lie exactly on one wall (the middle point within
    CLEAN_M of the chord); range noise of a centimetre leaves almost none."""
    p0, p1, p2 = points[:-2], points[1:-1], points[2:]
    chord = p2 - p0
    length = np.hypot(chord[:, 0], chord[:, 1])
    short = (length > 1e-6) & (length < 0.6)
    if not short.any():
        return False
    d = p1[short] - p0[short]
    off = np.abs(chord[short, 0] * d[:, 1] - chord[short, 1] * d[:, 0]) / length[short]
    return median(off) < CLEAN_M


def _is_wall(q: np.ndarray) -> bool:
    """Do these points (a line's, in its frame: along x) lie along it as a wall's would: long
    and thin, running its way? A cluster cut from walls of other directions does not."""
    if len(q) < MIN_LINE_POINTS:
        return False
    c = np.cov(q.T)
    tilt = 0.5 * math.degrees(math.atan2(2.0 * c[0, 1], c[0, 0] - c[1, 1]))
    return abs(tilt) <= MAX_LINE_TILT_DEG and c[0, 0] >= (MIN_ELONGATION ** 2) * c[1, 1]


def straighten_ranges(angles_deg: np.ndarray, ranges: np.ndarray, offset_deg: float,
                      wall_dirs_deg: tuple[float, ...]) -> np.ndarray:
    """``ranges`` (NaN where invalid; ``angles_deg`` in the robot frame) with the readings of
    noisy scans moved onto the wall line each one hit; clean scans (noise under ``NOISY_M``)
    and readings on no line come back as they are. ``offset_deg``: robot heading minus the
    snapped heading; ``wall_dirs_deg``: the walls' directions in the snapped frame."""
    return straighten_scan(snapped_scan(angles_deg, ranges, offset_deg), ranges, wall_dirs_deg)


def straighten_scan(scan: tuple[np.ndarray, np.ndarray, np.ndarray], ranges: np.ndarray,
                    wall_dirs_deg: tuple[float, ...]) -> np.ndarray:
    """``straighten_ranges`` of the fan's ``snapped_scan`` (one the caller already has)."""
    a, _, snapped = scan
    if len(a) < 2 * MIN_LINE_POINTS:
        return ranges
    if _clean(snapped):
        return ranges
    dirs = tuple(sorted({float(d) % 180.0 for d in wall_dirs_deg}))
    lines = find_lines(snapped, 0.0, dirs)
    fit = fit_lines(snapped, lines, 0.0) if lines else None
    # Only a scan whose walls run where the heading says (within a few degrees) is moved.
    if fit is None or fit.sigma_m < NOISY_M or abs(fit.dev_deg) > MAX_TURN_DEG:
        return ranges
    out = ranges.copy()
    ok = np.flatnonzero(np.isfinite(ranges))
    for d, members, kept, centre in fit.lines:
        if not _is_wall(rotate(snapped[members[kept]], -(d + fit.dev_deg))):
            continue
        # A ray at angle a meets the line {p . n = centre}, n the line's normal, at centre / (u . n).
        t = math.radians(d + fit.dev_deg + 90.0)
        cos_in = np.cos(a[members]) * math.cos(t) + np.sin(a[members]) * math.sin(t)
        steep = kept & (np.abs(cos_in) >= MIN_INCIDENCE) & (centre * cos_in > 0)
        out[ok[members[steep]]] = centre / cos_in[steep]
    return out
