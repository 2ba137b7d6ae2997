"""Compiled loops (numba) for the per-decision scan geometry: the numpy code they replace is
the reference, kept next to each caller, and ``tests/test_perception_kernels.py`` checks
that these give its results bit for bit.

Why that holds: each float below is computed by the same operations in the same order as
numpy computes it (no fastmath, so no reassociation and no fused multiply-add), the
reductions are minima (exact in any order; ties are between equal values) or integer sums,
and nothing transcendental is computed here: atan2, hypot, cos and sin stay with numpy/libm.
What changes is the overhead: one call instead of dozens of small array operations.
"""

from __future__ import annotations

import numba
import numpy as np

from perception._band_kernels import band_table, band_table_full  # noqa: F401
from perception._remainder import np_mod
from perception._components import components  # noqa: F401
from perception._compass_kernels import fan_steps, fan_usable, wall_votes  # noqa: F401
from perception._image_kernels import (blob_measures, colour_labels, frame_stats,  # noqa: F401
                                       label_boxes)

_INF = np.inf


@numba.njit(cache=True, nogil=True)
def near_points(pts: np.ndarray, origins: np.ndarray) -> np.ndarray:
    """The points (N x 2) strictly inside the origins' bounding box grown by 1 m (those
    ``scan_clearances`` tests), in their order."""
    lo_x, hi_x, lo_y, hi_y = origins[0, 0], origins[0, 0], origins[0, 1], origins[0, 1]
    for i in range(1, origins.shape[0]):
        lo_x, hi_x = min(lo_x, origins[i, 0]), max(hi_x, origins[i, 0])
        lo_y, hi_y = min(lo_y, origins[i, 1]), max(hi_y, origins[i, 1])
    lo_x, hi_x, lo_y, hi_y = lo_x - 1.0, hi_x + 1.0, lo_y - 1.0, hi_y + 1.0
    out = np.empty_like(pts)
    m = 0
    for j in range(pts.shape[0]):
        x, y = pts[j, 0], pts[j, 1]
        if x > lo_x and x < hi_x and y > lo_y and y < hi_y:
            out[m, 0], out[m, 1] = x, y
            m += 1
    return out[:m]


@numba.njit(cache=True, nogil=True)
def open_samples(walls: np.ndarray, depths: np.ndarray, positions: np.ndarray,
                 t: np.ndarray, u: np.ndarray, c: float, s: float,
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The entries (rows, cols) where ``walls >= depths`` (row-major, as ``nonzero``), and
    their bands' centre-line samples (E x T) in the robot frame: position + t x u, turned
    by (c, s)."""
    k_n, d_n, t_n = walls.shape[0], walls.shape[1], t.shape[1]
    e = 0
    for i in range(k_n):
        for k in range(d_n):
            if walls[i, k] >= depths[k]:
                e += 1
    rows, cols = np.empty(e, np.int64), np.empty(e, np.int64)
    x, y = np.empty((e, t_n)), np.empty((e, t_n))
    e = 0
    for i in range(k_n):
        for k in range(d_n):
            if walls[i, k] >= depths[k]:
                rows[e], cols[e] = i, k
                for j in range(t_n):
                    qx = positions[i, 0] + t[k, j] * u[k, 0]
                    qy = positions[i, 1] + t[k, j] * u[k, 1]
                    x[e, j] = qx * c - qy * s
                    y[e, j] = qx * s + qy * c
                e += 1
    return rows, cols, x, y


@numba.njit(cache=True, nogil=True)
def _search_left(a: np.ndarray, v: float) -> int:
    """``np.searchsorted(a, v)`` (side 'left'; NaN sorts last, as numpy orders it)."""
    lo, hi = 0, a.size
    while lo < hi:
        mid = (lo + hi) >> 1
        am = a[mid]
        if am < v or (v != v and am == am):
            lo = mid + 1
        else:
            hi = mid
    return lo


@numba.njit(cache=True, nogil=True)
def seen_depths(cols: np.ndarray, t: np.ndarray, ang: np.ndarray, dist: np.ndarray,
                fan: np.ndarray, r_wrapped: np.ndarray, margin: float) -> np.ndarray:
    """Per entry: how far along its band the samples were seen (the first unseen sample's
    t minus the first t; inf when all were): ``Visible.sees`` of each sample (its bearing
    ``ang`` and distance ``dist``) with the fan's sorted angles and wrapped ranges."""
    e_n, t_n = ang.shape
    out = np.empty(e_n)
    for e in range(e_n):
        k = cols[e]
        first = _INF
        for j in range(t_n):
            hi = _search_left(fan, ang[e, j])
            reach = min(r_wrapped[hi], r_wrapped[hi + 1])
            if not (dist[e, j] + margin < reach) and t[k, j] < first:
                first = t[k, j]
        out[e] = first - t[k, 0]
    return out


@numba.njit(cache=True, nogil=True)
def stretch_masks(walls: np.ndarray, depths: np.ndarray, known_depths: np.ndarray,
                  rows: np.ndarray, cols: np.ndarray, seen: np.ndarray,
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Per position: the open mask (bit k: ``walls >= depths`` and, at the entries given,
    ``seen >= depths``) and whether it is known (no direction open by ``known_depths`` on
    the walls is closed in the mask)."""
    k_n, d_n = walls.shape
    ok = np.empty((k_n, d_n), np.bool_)
    for i in range(k_n):
        for k in range(d_n):
            ok[i, k] = walls[i, k] >= depths[k]
    for e in range(rows.size):
        ok[rows[e], cols[e]] = seen[e] >= depths[cols[e]]
    m = np.zeros(k_n, np.int64)
    known = np.empty(k_n, np.bool_)
    for i in range(k_n):
        bits, wide = 0, 0
        for k in range(d_n):
            if ok[i, k]:
                bits |= 1 << k
            if walls[i, k] >= known_depths[k]:
                wide |= 1 << k
        m[i] = bits
        known[i] = (wide & ~bits) == 0
    return m, known


@numba.njit(cache=True, nogil=True)
def spike_filter(r: np.ndarray, lo: float, hi: float, half: int, spike_abs: float,
                 spike_rel: float) -> np.ndarray:
    """``openings._clean_scan``'s readings: NaN outside (lo, hi) and where a reading lies
    short of its circular window's median (2 ``half`` + 1 rays) by more than
    ``spike_abs + spike_rel * median``."""
    n = r.size
    v = np.empty(n)
    for i in range(n):
        x = r[i]
        v[i] = x if (np.isfinite(x) and x > lo and x < hi) else np.nan
    out = np.empty(n)
    win = np.empty(2 * half + 1)
    for i in range(n):
        cnt = 0
        for d in range(-half, half + 1):
            x = v[(i + d) % n]
            if x == x:                          # finite: NaN is the only other value here
                j = cnt                         # insertion sort, ascending
                while j > 0 and win[j - 1] > x:
                    win[j] = win[j - 1]
                    j -= 1
                win[j] = x
                cnt += 1
        x = v[i]
        if x != x:
            out[i] = np.nan
            continue
        if cnt == 0:
            out[i] = x
            continue
        if cnt % 2 == 1:
            med = win[(cnt - 1) // 2]
        else:
            med = (win[cnt // 2 - 1] + win[cnt // 2]) / 2
        out[i] = np.nan if med - x > spike_abs + spike_rel * med else x
    return out


@numba.njit(cache=True, nogil=True)
def wall_pairs(pts: np.ndarray, a: np.ndarray, kinds: np.ndarray, ux: np.ndarray,
               uy: np.ndarray, tol: float, slope: float, gap_max: float, period: float,
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """For each neighbouring pair (i, i + 1 mod n) of scan points: ``walls._line_codes``'
    code (the first wall direction whose line holds both; -1: none; ``kinds`` 0: x = const,
    1: y = const, 2: along (ux, uy)), the angular gap (mod ``period``), whether the pair lies
    on one wall with no hole between, and the other pairs without a hole (their i)."""
    n = pts.shape[0]
    codes = np.full(n, -1, np.int64)
    gaps = np.empty(n)
    on_wall = np.zeros(n, np.bool_)
    others = np.empty(n, np.int64)
    n_other = 0
    for i in range(n):
        j = (i + 1) % n
        dx, dy = pts[j, 0] - pts[i, 0], pts[j, 1] - pts[i, 1]
        for q in range(kinds.size):
            if kinds[q] == 0:
                off, run = abs(dx), abs(dy)
            elif kinds[q] == 1:
                off, run = abs(dy), abs(dx)
            else:
                off, run = abs(dx * -uy[q] + dy * ux[q]), abs(dx * ux[q] + dy * uy[q])
            if off <= tol and off <= slope * run:
                codes[i] = q
                break
        gaps[i] = np_mod(a[j] - a[i], period)
        if gaps[i] <= gap_max:
            if codes[i] >= 0:
                on_wall[i] = True
            else:
                others[n_other] = i
                n_other += 1
    return codes, gaps, on_wall, others[:n_other]


@numba.njit(cache=True, nogil=True)
def wall_segments(pts: np.ndarray, on_wall: np.ndarray, leg_keys: np.ndarray,
                  leg_a: np.ndarray, leg_b: np.ndarray, run_a: np.ndarray, run_b: np.ndarray,
                  step: float, ahead_step: float,
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``densify_scan``'s segments to fill: the wall pieces (pairs on one wall, key 2 i, and
    corner legs, in key order), the run-ons, the wall pieces again; their starts, their
    vectors (end - start) and fill steps (``step``, then ``ahead_step`` for the repeat)."""
    n, n_legs, n_runs = pts.shape[0], leg_keys.size, run_a.shape[0]
    n_walls = n_legs
    for i in range(n):
        if on_wall[i]:
            n_walls += 1
    m = 2 * n_walls + n_runs
    start, vec, steps = np.empty((m, 2)), np.empty((m, 2)), np.empty(m)
    w, leg = 0, 0
    for i in range(n + 1):
        # the legs keyed before 2 i, then pair i (keys are distinct: a pair is one or other)
        while leg < n_legs and (i == n or leg_keys[leg] < 2 * i):
            for c in range(2):
                start[w, c] = leg_a[leg, c]
                vec[w, c] = leg_b[leg, c] - leg_a[leg, c]
            w += 1
            leg += 1
        if i < n and on_wall[i]:
            j = (i + 1) % n
            for c in range(2):
                start[w, c] = pts[i, c]
                vec[w, c] = pts[j, c] - pts[i, c]
            w += 1
    for r in range(n_runs):
        for c in range(2):
            start[n_walls + r, c] = run_a[r, c]
            vec[n_walls + r, c] = run_b[r, c] - run_a[r, c]
    steps[:n_walls + n_runs] = step
    start[n_walls + n_runs:] = start[:n_walls]
    vec[n_walls + n_runs:] = vec[:n_walls]
    steps[n_walls + n_runs:] = ahead_step
    return start, vec, steps


@numba.njit(cache=True, nogil=True)
def fill_views(pts: np.ndarray, start: np.ndarray, vec: np.ndarray, lengths: np.ndarray,
               steps: np.ndarray, n_fine: int, ends: np.ndarray, n_corners: int, c: float,
               s: float) -> tuple[np.ndarray, np.ndarray]:
    """``densify_scan``'s two views, turned by (c, s) into the robot frame: the points, the
    fill of the first ``n_fine`` segments and every end; the points, the fill of the others
    and the corners. A segment of length L gets ceil(L / step) - 1 points, point m at m / n
    of the way (``walls._fill_runs``)."""
    m_n = start.shape[0]
    per = np.empty(m_n, np.int64)
    cnt = np.empty(m_n, np.int64)
    total_fine, total = 0, 0
    for k in range(m_n):
        cnt[k] = np.int64(np.ceil(lengths[k] / steps[k]))
        per[k] = max(cnt[k] - 1, 0)
        total += per[k]
        if k < n_fine:
            total_fine += per[k]
    n = pts.shape[0]
    dense = np.empty((n + total_fine + ends.shape[0], 2))
    seen = np.empty((n + total - total_fine + n_corners, 2))
    for i in range(n):
        x, y = pts[i, 0], pts[i, 1]
        dense[i, 0] = seen[i, 0] = x * c - y * s
        dense[i, 1] = seen[i, 1] = x * s + y * c
    row_d, row_s = n, n
    for k in range(m_n):
        for q in range(1, per[k] + 1):
            t = q / cnt[k]
            x = start[k, 0] + t * vec[k, 0]
            y = start[k, 1] + t * vec[k, 1]
            if k < n_fine:
                dense[row_d, 0], dense[row_d, 1] = x * c - y * s, x * s + y * c
                row_d += 1
            else:
                seen[row_s, 0], seen[row_s, 1] = x * c - y * s, x * s + y * c
                row_s += 1
    for e in range(ends.shape[0]):
        x, y = ends[e, 0], ends[e, 1]
        dense[row_d, 0], dense[row_d, 1] = x * c - y * s, x * s + y * c
        row_d += 1
        if e < n_corners:
            seen[row_s, 0], seen[row_s, 1] = x * c - y * s, x * s + y * c
            row_s += 1
    return dense, seen


@numba.njit(cache=True, nogil=True)
def sectors_valid(angles: np.ndarray, valid: np.ndarray, directions: np.ndarray,
                  half_deg: float, min_share: float) -> np.ndarray:
    """``openings._sectors_valid``: per direction, are there rays within ``half_deg`` of it
    (wrapped to [-180, 180)), and at least ``min_share`` of them valid?"""
    out = np.zeros(directions.size, np.bool_)
    for k in range(directions.size):
        n_near, n_valid = 0, 0
        for i in range(angles.size):
            if abs(np_mod(angles[i] - directions[k] + 180.0, 360.0) - 180.0) <= half_deg:
                n_near += 1
                if valid[i]:
                    n_valid += 1
        out[k] = n_near > 0 and n_valid / n_near >= min_share
    return out
