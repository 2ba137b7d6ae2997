"""Small numpy helpers that give exactly numpy's results with less per-call overhead.

The detectors call these on short arrays many times per decision, where numpy's wrappers
(argument checks, dispatch) cost more than the arithmetic.
"""

from __future__ import annotations

import numpy as np


def median(x: np.ndarray) -> float:
    """``float(np.median(x))`` of a 1-D floating array, bit for bit: the mean of the two middle
    values is taken in the array's own dtype, as ``np.median`` does; NaN when ``x`` holds a NaN
    or is empty."""
    n = x.size
    if n == 0:
        return float("nan")
    h = n // 2
    p = x.copy()                                   # np.partition's copy, minus its wrapper
    p.partition((h, n - 1) if n % 2 else (h - 1, h, n - 1))           # NaN sort last
    if p[n - 1] != p[n - 1]:
        return float("nan")
    return float(p[h]) if n % 2 else float((p[h - 1] + p[h]) / 2)


def pairs(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``np.column_stack([x, y])`` of two 1-D arrays, minus its checks."""
    out = np.empty((len(x), 2), np.result_type(x, y))
    out[:, 0] = x
    out[:, 1] = y
    return out


def ahead_by(x: np.ndarray, s: int) -> np.ndarray:
    """``np.roll(x, -s, axis=0)``: row i holds row (i + s) mod n of ``x`` (a copy, at the cost
    of one concatenation)."""
    n = len(x)
    if n == 0:
        return x.copy()
    s %= n
    return np.concatenate([x[s:], x[:s]])
