"""``openings.refine_axis_offset``'s array work as compiled loops: the fan's usable readings,
the neighbouring points' steps, and the wall pieces that vote. The transcendental parts (cos,
sin, arctan2, hypot, the complex exponential) stay with numpy between these calls, and so do
the sort and the sums of the weighted median, so every float is numpy's (``_kernels``' module
notes); what goes is some fifty small array operations a scan.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from perception._remainder import np_mod

_DEG = math.pi / 180.0      # numpy's radians: x * (pi / 180)
_RAD = 180.0 / math.pi      # numpy's degrees: x * (180 / pi)


@numba.njit(cache=True, nogil=True)
def fan_usable(a: np.ndarray, r: np.ndarray, lo: float, hi: float,
               ) -> tuple[np.ndarray, np.ndarray]:
    """The readings in (lo, hi) (finite): their angles in radians and their ranges."""
    n = 0
    for i in range(r.size):
        if math.isfinite(r[i]) and r[i] > lo and r[i] < hi:
            n += 1
    rad, rr = np.empty(n), np.empty(n)
    n = 0
    for i in range(r.size):
        if math.isfinite(r[i]) and r[i] > lo and r[i] < hi:
            rad[n] = a[i] * _DEG
            rr[n] = r[i]
            n += 1
    return rad, rr


@numba.njit(cache=True, nogil=True)
def fan_steps(r: np.ndarray, c: np.ndarray, s: np.ndarray,
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The points (n, 2), the step from each to the next and from the next to the one after
    (n, 2 each), round the fan: arrays laid out as the numpy code's, so that numpy's
    functions read them as they read its own."""
    n = r.size
    pts, d1, d2 = np.empty((n, 2)), np.empty((n, 2)), np.empty((n, 2))
    for i in range(n):
        pts[i, 0] = r[i] * c[i]
        pts[i, 1] = r[i] * s[i]
    for i in range(n):
        j, k = (i + 1) % n, (i + 2) % n
        for q in range(2):
            d1[i, q] = pts[j, q] - pts[i, q]
            d2[i, q] = pts[k, q] - pts[j, q]
    return pts, d1, d2


@numba.njit(cache=True, nogil=True)
def wall_votes(turn: np.ndarray, a1: np.ndarray, l1: np.ndarray, l2: np.ndarray,
               dist: np.ndarray, straight_rad: float, pair_max: float, reach: float,
               guess_deg: float, span_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """The pieces that vote: straight on (|turn| below ``straight_rad``), short steps, near;
    each one's offset from the guess (deg, folded to [-22.5, 22.5)) and its weight (the
    first step's length), those within ``span_deg``, in the fan's order."""
    n = turn.size
    dev = np.empty(n)
    w = np.empty(n)
    m = 0
    for i in range(n):
        if abs(turn[i]) < straight_rad and l1[i] < pair_max and l2[i] < pair_max \
                and l1[i] > 1e-4 and dist[i] < reach:
            off = np_mod(-(a1[i] * _RAD) + 22.5, 45.0) - 22.5
            d = np_mod(off - guess_deg + 22.5, 45.0) - 22.5
            if abs(d) <= span_deg:
                dev[m] = d
                w[m] = l1[i]
                m += 1
    return dev[:m], w[:m]
