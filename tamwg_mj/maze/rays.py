"""Exact ray casting against wall segments, and the affordances it implies (pure numpy).

The kinematic world perceives through these (as the NSL rat was handed exact distances and
angles); the perception benchmark and the maze's own counts use them as ground truth.
"""

from __future__ import annotations

import math

import numpy as np

from perception.ahead import direction_half_widths


def ray_distances(segments: np.ndarray, x: float | np.ndarray, y: float | np.ndarray,
                  angles_rad: np.ndarray) -> np.ndarray:
    """Distance from (x, y) along each world angle to the nearest wall (inf when none).

    ``x`` and ``y`` may be arrays of one origin per ray.
    """
    angles = np.atleast_1d(np.asarray(angles_rad, dtype=float))
    ox = np.broadcast_to(np.asarray(x, dtype=float), angles.shape)[:, None]
    oy = np.broadcast_to(np.asarray(y, dtype=float), angles.shape)[:, None]
    dx, dy = np.cos(angles)[:, None], np.sin(angles)[:, None]
    x0, y0, x1, y1 = (segments[:, k][None, :] for k in range(4))
    ex, ey = x1 - x0, y1 - y0
    denom = dx * ey - dy * ex
    with np.errstate(divide="ignore", invalid="ignore"):
        t = ((x0 - ox) * ey - (y0 - oy) * ex) / denom      # along the ray
        u = ((x0 - ox) * dy - (y0 - oy) * dx) / denom      # along the segment
    hit = (np.abs(denom) > 1e-12) & (t >= 0) & (u >= -1e-9) & (u <= 1 + 1e-9)
    return np.where(hit, t, np.inf).min(axis=1)


def band_clearances(segments: np.ndarray, x: float | np.ndarray, y: float | np.ndarray,
                    angles_rad: np.ndarray, half_width: float | np.ndarray) -> np.ndarray:
    """Free distance along each angle for a band of the robot's width.

    ``x``, ``y`` and ``half_width`` may be arrays of one per angle. Three parallel rays (centre and
    both edges) find the walls the band runs into; a wall corner can still poke into the band
    between the rays, so wall end points lying inside the band ahead count too.
    """
    angles = np.atleast_1d(np.asarray(angles_rad, dtype=float))
    ox = np.broadcast_to(np.asarray(x, dtype=float), angles.shape)
    oy = np.broadcast_to(np.asarray(y, dtype=float), angles.shape)
    hw = np.broadcast_to(np.asarray(half_width, dtype=float), angles.shape)
    a = np.repeat(angles, 3)
    o = (hw[:, None] * np.array([-1.0, 0.0, 1.0])[None, :]).ravel()
    d = ray_distances(segments, np.repeat(ox, 3) - o * np.sin(a), np.repeat(oy, 3) + o * np.cos(a), a)
    clear = d.reshape(angles.size, 3).min(axis=1)
    px = np.concatenate([segments[:, 0], segments[:, 2]])[None, :] - ox[:, None]
    py = np.concatenate([segments[:, 1], segments[:, 3]])[None, :] - oy[:, None]
    ux, uy = np.cos(angles)[:, None], np.sin(angles)[:, None]
    along = px * ux + py * uy
    across = np.abs(py * ux - px * uy)
    inside = (along > 0) & (across < hw[:, None])
    corner = np.where(inside, along, np.inf).min(axis=1)
    return np.minimum(clear, corner)


def segment_clearances(segments: np.ndarray, x: float, y: float, snapped_deg: float):
    """A clearance function for ``perception.ahead``: positions in the snapped frame of a rat
    at (x, y) facing ``snapped_deg`` -> band clearances along the eight snapped directions."""
    c, s = math.cos(math.radians(snapped_deg)), math.sin(math.radians(snapped_deg))
    angles = np.radians(snapped_deg + 45.0 * np.arange(8))

    def clear(positions: np.ndarray, widths: np.ndarray) -> np.ndarray:
        k = len(positions)
        wx = x + positions[:, 0] * c - positions[:, 1] * s
        wy = y + positions[:, 0] * s + positions[:, 1] * c
        out = band_clearances(segments, np.repeat(wx, 8), np.repeat(wy, 8), np.tile(angles, k),
                              np.tile(widths, k))
        return out.reshape(k, 8)

    return clear


def open_directions(segments: np.ndarray, x: float, y: float, half_width: float,
                    depths: np.ndarray, heading_index: int = 0) -> int:
    """The absolute directions (bit j = 45 j degrees) whose robot-wide band is free for at
    least its depth at (x, y); ``depths`` (8) and the band widths (wider diagonally) are
    relative to direction ``heading_index``."""
    widths = direction_half_widths(half_width, heading_index)
    clear = band_clearances(segments, x, y, np.radians(45.0 * np.arange(8)), widths)
    return int(sum(1 << j for j in range(8) if clear[j] >= depths[(j - heading_index) % 8]))


def open_directions_along(segments: np.ndarray, xs: np.ndarray, ys: np.ndarray,
                          half_width: float, depths: np.ndarray, heading_index: int = 0
                          ) -> list[int]:
    """``open_directions`` at each of the points (``xs``, ``ys``), in one pass (the same
    element-wise arithmetic, so the same masks)."""
    n = len(xs)
    if n == 0:
        return []
    widths = direction_half_widths(half_width, heading_index)
    angles = np.radians(45.0 * np.arange(8))
    clear = band_clearances(segments, np.repeat(np.asarray(xs, float), 8),
                            np.repeat(np.asarray(ys, float), 8), np.tile(angles, n),
                            np.tile(widths, n)).reshape(n, 8)
    need = np.asarray(depths, float)[(np.arange(8) - heading_index) % 8]
    return ((clear >= need[None, :]) @ (1 << np.arange(8))).tolist()
