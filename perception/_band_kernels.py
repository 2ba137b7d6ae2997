"""The band table (``perception.ahead.scan_clearances``, ``openings.band_clearances``) as a
compiled loop: for each origin and direction, the nearest point ahead within a band. The
same arithmetic as the numpy reference (``perception._kernels``' module notes say why that
is bit for bit); the windows below only skip the tests that cannot pass.
"""

from __future__ import annotations

import math

import numba
import numpy as np

_INF = np.inf


@numba.njit(cache=True, nogil=True)
def _sorted_by_key(q: np.ndarray, ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``q`` ascending with ``ids`` alongside; origins along a line (the usual case) come
    already ordered one way or the other, which needs no sort."""
    up = down = True
    for i in range(1, q.size):
        up = up and q[i - 1] <= q[i]
        down = down and q[i - 1] >= q[i]
    if up:
        return q, ids
    if down:
        return q[::-1].copy(), ids[::-1].copy()
    order = np.argsort(q)
    return q[order], ids[order]


FEW_ORIGINS = 4     # up to this many origins, windows cost more than they save


@numba.njit(cache=True, nogil=True)
def _band_table_all(pts: np.ndarray, origins: np.ndarray, ux: np.ndarray, uy: np.ndarray,
                    widths: np.ndarray, x_axis_exact: bool) -> np.ndarray:
    """``band_table`` testing every origin against every point (for a few origins)."""
    k_n, d_n, n_n = origins.shape[0], ux.size, pts.shape[0]
    out = np.full((k_n, d_n), _INF)
    for i in range(k_n):
        x0, y0 = origins[i, 0], origins[i, 1]
        for n in range(n_n):
            rx = pts[n, 0] - x0
            ry = pts[n, 1] - y0
            for k in range(d_n):
                if x_axis_exact and ux[k] == 1.0 and uy[k] == 0.0:
                    along = rx
                    lat = abs(ry)
                else:
                    along = rx * ux[k] + ry * uy[k]
                    lat = abs(ry * ux[k] - rx * uy[k])
                if along > 0 and lat < widths[k] and along < out[i, k]:
                    out[i, k] = along
    return out


@numba.njit(cache=True, nogil=True)
def _spacing(qs: np.ndarray) -> tuple[float, float, float]:
    """Sorted keys as an even progression: its start, step and the largest departure of a
    key from it (origins along a line, the usual case, are evenly spaced: a tiny one)."""
    m = qs.size
    q0 = qs[0]
    step = (qs[m - 1] - q0) / (m - 1) if m > 1 else 0.0
    spread = 0.0
    for i in range(m):
        spread = max(spread, abs(qs[i] - (q0 + i * step)))
    return q0, step, spread * 2.0 + 1e-12 * (abs(q0) + abs(qs[m - 1]) + 1.0)


@numba.njit(cache=True, nogil=True)
def _window(qs: np.ndarray, q0: float, step: float, spread: float, lo_v: float,
            hi_v: float) -> tuple[int, int]:
    """Indices [lo, hi) of the sorted keys that may lie in [lo_v, hi_v]: every such key is
    inside (the range is padded by the keys' departure from the progression and by an index
    on each side); a few outside may be too, which costs a test, not a result."""
    m = qs.size
    lo_v -= spread
    hi_v += spread
    if not (math.isfinite(lo_v) and math.isfinite(hi_v)):
        if hi_v != hi_v or lo_v != lo_v:
            return 0, 0
        return np.searchsorted(qs, lo_v), np.searchsorted(qs, hi_v, side="right")
    if step <= 0.0:
        return (0, m) if lo_v <= q0 <= hi_v else (0, 0)
    a = (lo_v - q0) / step
    b = (hi_v - q0) / step
    lo = 0 if a < 1.0 else (m if a > m else int(math.floor(a)) - 1)
    hi = m if b > m - 2 else (0 if b < -2.0 else int(math.ceil(b)) + 2)
    return max(lo, 0), min(max(hi, 0), m)


@numba.njit(cache=True, nogil=True)
def band_table(pts: np.ndarray, origins: np.ndarray, ux: np.ndarray, uy: np.ndarray,
               widths: np.ndarray, x_axis_exact: bool) -> np.ndarray:
    """(K, D): for each origin i and direction k (unit vector (ux, uy)[k]), the least
    ``fwd = rx * ux + ry * uy`` (r = point - origin) of the points with ``fwd > 0`` and
    ``|ry * ux - rx * uy| < widths[k]``; inf when none. ``x_axis_exact``: a direction
    (1, 0) takes ``fwd = rx`` and ``|lat| = |ry|`` (``scan_clearances``' shortcut).

    The lateral offset is ``|p - q|`` with p = py ux - px uy of the point and q = y0 ux - x0 uy
    of the origin, so only the origins whose q lies within the width (and a rounding slack)
    of p can take a point: they are found by bisection in the sorted q's, and each is tested
    with the formula above, so the table is the full loop's, bit for bit, at a fraction of
    its cost (a point blocks a band over a few origins, not all)."""
    k_n, d_n, n_n = origins.shape[0], ux.size, pts.shape[0]
    if k_n <= FEW_ORIGINS:
        return _band_table_all(pts, origins, ux, uy, widths, x_axis_exact)
    out = np.full((k_n, d_n), _INF)
    if n_n == 0:
        return out
    reach = 0.0
    for i in range(k_n):
        reach = max(reach, abs(origins[i, 0]) + abs(origins[i, 1]))
    q = np.empty(k_n)
    ids = np.empty(k_n, np.int64)
    for k in range(d_n):
        width = widths[k]
        if not width > 0:
            continue                # |lat| < width never holds
        m = 0
        for i in range(k_n):
            v = origins[i, 1] * ux[k] - origins[i, 0] * uy[k]
            if math.isfinite(v):    # an origin at NaN or inf takes no point
                q[m] = v
                ids[m] = i
                m += 1
        qs, os_ = _sorted_by_key(q[:m], ids[:m])
        if m == 0:
            continue
        q0, step, spread = _spacing(qs)
        straight = x_axis_exact and ux[k] == 1.0 and uy[k] == 0.0
        for n in range(n_n):
            px, py = pts[n, 0], pts[n, 1]
            p = py * ux[k] - px * uy[k]
            if not math.isfinite(p):
                continue            # such a point never blocks (its fwd or lat is not finite)
            # rounding of the exact formula against |p - q|: far below this slack
            slack = 1e-9 + 1e-12 * (abs(px) + abs(py) + reach)
            lo, hi = _window(qs, q0, step, spread, p - width - slack, p + width + slack)
            for t in range(lo, hi):
                i = os_[t]
                rx = px - origins[i, 0]
                ry = py - origins[i, 1]
                if straight:
                    along = rx
                    lat = abs(ry)
                else:
                    along = rx * ux[k] + ry * uy[k]
                    lat = abs(ry * ux[k] - rx * uy[k])
                if along > 0 and lat < width and along < out[i, k]:
                    out[i, k] = along
    return out


def band_table_full(pts: np.ndarray, origins: np.ndarray, ux: np.ndarray, uy: np.ndarray,
                    widths: np.ndarray, x_axis_exact: bool) -> np.ndarray:
    """``band_table`` as the plain loop over every origin, point and direction (numpy; the
    reference its pruning is checked against)."""
    out = np.full((origins.shape[0], ux.size), _INF)
    with np.errstate(invalid="ignore", over="ignore"):
        for i in range(origins.shape[0]):
            rx = pts[:, 0] - origins[i, 0]
            ry = pts[:, 1] - origins[i, 1]
            for k in range(ux.size):
                if x_axis_exact and ux[k] == 1.0 and uy[k] == 0.0:
                    along, lat = rx, np.abs(ry)
                else:
                    along = rx * ux[k] + ry * uy[k]
                    lat = np.abs(ry * ux[k] - rx * uy[k])
                hit = (along > 0) & (lat < widths[k])
                if hit.any():
                    out[i, k] = along[hit].min()
    return out
