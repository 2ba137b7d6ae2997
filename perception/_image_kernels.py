"""Compiled loops (numba) for the camera frames: a blob's measures (``blobs._blobs_numpy``
is the reference) and the colour labels (``colour.classify``'s OpenCV passes).

Bit for bit because each value is computed as numpy computes it: float32 where numpy works
in float32 (a scalar the numpy code mixes in is cast to float32 first, as NEP 50 casts a
Python scalar), numpy's own summation orders (pairwise along a row, ``_pairwise``; row by
row down a column), medians from sorted values, and nothing transcendental.
"""

from __future__ import annotations

import numba
import numpy as np

# (float32 constants are written np.float32(...) in the loops: a float32 global would be
# unpickled at every call)


@numba.njit(cache=True, nogil=True)
def _block(a: np.ndarray, lo: int, n: int, zero):
    """numpy's pairwise sum of a[lo:lo + n], n <= 128, in a's dtype (``zero``): a plain loop
    under 8 terms, else eight running sums."""
    if n < 8:
        res = zero
        for i in range(lo, lo + n):
            res += a[i]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    while i < n - (n % 8):
        j = lo + i
        r0 += a[j]
        r1 += a[j + 1]
        r2 += a[j + 2]
        r3 += a[j + 3]
        r4 += a[j + 4]
        r5 += a[j + 5]
        r6 += a[j + 6]
        r7 += a[j + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@numba.njit(cache=True, nogil=True)
def _pairwise(a: np.ndarray, lo: int, n: int, zero):
    """numpy's pairwise sum of a[lo:lo + n] (``np.add.reduce`` of a contiguous run is 0 +
    this): blocks of at most 128, halves (rounded to 8) above, added as numpy's recursion
    adds them. Walked with a stack: numba's cache mis-links a self-recursive function."""
    if n <= 128:
        return _block(a, lo, n, zero)
    los, ns = np.empty(64, np.int64), np.empty(64, np.int64)
    state = np.zeros(64, np.int64)
    left, right = np.full(64, zero), np.full(64, zero)
    d = 0
    los[0], ns[0] = lo, n
    while True:
        m = ns[d]
        if m <= 128:
            v = _block(a, los[d], m, zero)
        else:
            half = m // 2
            half -= half % 8
            if state[d] < 2:                   # descend into the left, then the right half
                state[d] += 1
                los[d + 1] = los[d] if state[d] == 1 else los[d] + half
                ns[d + 1] = half if state[d] == 1 else m - half
                state[d + 1] = 0
                d += 1
                continue
            v = left[d] + right[d]
        if d == 0:
            return v
        d -= 1
        if state[d] == 1:
            left[d] = v
        else:
            right[d] = v


@numba.njit(cache=True, nogil=True)
def _median32(v: np.ndarray) -> float:
    """``numeric.median`` of a non-empty float32 array (the middle pair's mean in float32)."""
    p = np.sort(v)
    n = p.size
    h = n // 2
    if p[n - 1] != p[n - 1]:
        return np.nan
    if n % 2:
        return float(p[h])
    return float((p[h - 1] + p[h]) / np.float32(2.0))


@numba.njit(cache=True, nogil=True)
def _column_sums(cov: np.ndarray, r0: int, r1: int, use: np.ndarray) -> np.ndarray:
    """``np.add.reduce(cov[r0:r1][use], axis=0)``: row by row, or pairwise down a lone column
    (numpy then reduces along the column)."""
    w = cov.shape[1]
    out = np.zeros(w, np.float32)
    if w == 1:
        col = np.empty(r1 - r0, np.float32)
        m = 0
        for r in range(r0, r1):
            if use[r]:
                col[m] = cov[r, 0]
                m += 1
        out[0] = np.float32(0.0) + _pairwise(col, 0, m, np.float32(0.0))
        return out
    for r in range(r0, r1):
        if use[r]:
            for j in range(w):
                out[j] += cov[r, j]
    return out


@numba.njit(cache=True, nogil=True)
def blob_measures(labels: np.ndarray, ox: int, oy: int, stats: np.ndarray, hsv: np.ndarray,
                  hue_label: np.ndarray, k: int, hue_table: np.ndarray, hue_tol: float,
                  min_area: int, soft_sat_min: int, full_row_tol: float, cy: float,
                  fy: float, factors: np.ndarray,
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``blobs._blobs_numpy``'s numbers for each component c >= 1 of ``labels`` (the
    connected components of colour ``k`` in the box at (ox, oy), with their ``stats``):
    kept (area and hue test passed), its [u_lo, u_hi) edges, and its columns' top and
    bottom tans, stacked (2, sum of kept widths; kept c's from ``start[c]``)."""
    h_img, w_img = hue_label.shape
    bh, bw = labels.shape
    n = stats.shape[0]
    kept = np.zeros(n, np.bool_)
    edges = np.zeros((n, 2))
    start = np.zeros(n + 1, np.int64)
    tans = np.empty((2, max(1, int(stats[:, 2].sum()))))
    off = 0
    for c in range(1, n):
        start[c] = off
        x, y, w, h, area = stats[c, 0], stats[c, 1], stats[c, 2], stats[c, 3], stats[c, 4]
        if area < min_area:
            continue
        x, y = x + ox, y + oy
        wy0, wy1 = max(y - 1, 0), min(y + h + 1, h_img)
        wx0, wx1 = max(x - 1, 0), min(x + w + 1, w_img)
        hh, ww = wy1 - wy0, wx1 - wx0
        comp = np.zeros((hh, ww), np.bool_)
        n_comp = 0
        for i in range(hh):
            li = wy0 + i - oy
            if li < 0 or li >= bh:
                continue
            for j in range(ww):
                lj = wx0 + j - ox
                if 0 <= lj < bw and labels[li, lj] == c:
                    comp[i, j] = True
                    n_comp += 1
        hues = np.empty(n_comp, np.float32)
        chroma = np.empty((hh, ww), np.float32)
        soft = np.empty((hh, ww), np.bool_)
        m = 0
        for i in range(hh):
            for j in range(ww):
                sat = hsv[wy0 + i, wx0 + j, 1]
                val = hsv[wy0 + i, wx0 + j, 2]
                chroma[i, j] = np.float32(sat) * np.float32(val) / np.float32(255.0)
                soft[i, j] = hue_label[wy0 + i, wx0 + j] == k and sat >= soft_sat_min
                if comp[i, j]:
                    hues[m] = hue_table[hsv[wy0 + i, wx0 + j, 0]]
                    m += 1
        if _median32(hues) > hue_tol:
            continue            # an off-palette hue that merely brushes the tolerance band
        core_px = np.empty(n_comp, np.float32)
        m = 0
        for i in range(hh):
            for j in range(ww):
                if comp[i, j]:
                    core_px[m] = chroma[i, j]
                    m += 1
        core = _median32(core_px) if n_comp else 255.0
        div = np.float32(max(0.9 * core, 1.0))
        # coverage: chroma over the core, at most 1, where soft and next to the component
        # (``cv2.dilate`` by a 3 x 3 square, nothing outside the window)
        cov = np.empty((hh, ww), np.float32)
        for i in range(hh):
            for j in range(ww):
                grown = False
                for di in range(max(i - 1, 0), min(i + 2, hh)):
                    for dj in range(max(j - 1, 0), min(j + 2, ww)):
                        grown = grown or comp[di, dj]
                v = min(chroma[i, j] / div, np.float32(1.0))
                cov[i, j] = v * (np.float32(1.0) if (soft[i, j] and grown) else np.float32(0.0))
        # the column extent from the full-width rows of the upper half below the rim
        top = y - wy0 + (1 if h > 4 else 0)
        top_end = min(max(top + 1, y - wy0 + (h + 1) // 2), hh)
        sums = np.empty(top_end - top, np.float32)
        for r in range(top, top_end):
            sums[r - top] = np.float32(0.0) + _pairwise(cov[r], 0, ww, np.float32(0.0))
        cut = sums.max() - np.float32(full_row_tol)
        use = np.zeros(hh, np.bool_)
        n_rows = 0
        for r in range(top, top_end):
            if sums[r - top] >= cut:
                use[r] = True
                n_rows += 1
        row_mean = _column_sums(cov, top, top_end, use)
        for j in range(ww):
            row_mean[j] = np.float32(np.float64(row_mean[j]) / np.float64(n_rows))
        total = float(np.float32(0.0) + _pairwise(row_mean, 0, ww, np.float32(0.0)))
        lo = hi = 0.0
        if not total <= 0:
            weighted = np.empty(ww)
            for j in range(ww):
                weighted[j] = np.float64(row_mean[j]) * (j + 0.5)
            mid = (0.0 + _pairwise(weighted, 0, ww, 0.0)) / total
            lo, hi = mid - total / 2, mid + total / 2
        edges[c, 0], edges[c, 1] = lo + wx0, hi + wx0
        # per-column top and bottom edges about a reference row, as tans of the elevation
        ref = y - wy0 + h // 2
        every = np.ones(hh, np.bool_)
        above = _column_sums(cov, 0, ref, every)
        below = _column_sums(cov, ref, hh, every)
        base = np.float32(wy0 + ref)
        for j in range(w):
            jw = x - wx0 + j
            t = (cy - np.float64(base - above[jw])) / fy / factors[x + j]
            b = (cy - np.float64(base + below[jw])) / fy / factors[x + j]
            if y == 0:
                t = np.nan
            if y + h >= h_img:
                b = np.nan
            if h > 0 and not comp[y - wy0 + h // 2, jw]:
                t = b = np.nan
            tans[0, off + j], tans[1, off + j] = t, b
        kept[c] = True
        off += w
    start[n] = off
    return kept, edges, start, tans


@numba.njit(cache=True, nogil=True)
def colour_labels(hsv: np.ndarray, lut: np.ndarray, sat_min: int, val_min: int,
                  ) -> tuple[np.ndarray, np.ndarray]:
    """``classify``'s (label, hue_label) of a C-contiguous HSV frame: the hue's palette
    label, and it again where the pixel is saturated and bright enough (else 0). (Two
    branch-free passes: the lookups, then the mask; half the time of one branching pass.)"""
    h, w = hsv.shape[0], hsv.shape[1]
    n = h * w
    flat = hsv.reshape(n * 3)
    hue_label = np.empty((h, w), np.uint8)
    label = np.empty((h, w), np.uint8)
    hl, lb = hue_label.reshape(n), label.reshape(n)
    for p in range(n):
        hl[p] = lut[flat[3 * p]]
    for p in range(n):
        ok = (flat[3 * p + 1] >= sat_min) & (flat[3 * p + 2] >= val_min)
        lb[p] = hl[p] * np.uint8(ok)
    return label, hue_label


@numba.njit(cache=True, nogil=True)
def frame_stats(image: np.ndarray, dark: int) -> tuple[int, int, int, int]:
    """``frames.frame_problem``'s numbers over every other row and column: the brightest
    green; the brightest of any channel when that green is darker than ``dark`` (else the
    green's again: the frame is not black); the sums of |difference| between horizontal and
    between vertical neighbours of the green (exact integers, as ``cv2.norm`` L1 gives)."""
    hh, ww = (image.shape[0] + 1) // 2, (image.shape[1] + 1) // 2
    g_max, across, down = 0, 0, 0
    prev, cur = np.empty(ww, np.int64), np.empty(ww, np.int64)
    for i in range(hh):
        for j in range(ww):
            cur[j] = image[2 * i, 2 * j, 1]
        for j in range(ww):
            g_max = max(g_max, cur[j])
        for j in range(1, ww):
            across += abs(cur[j] - cur[j - 1])
        if i > 0:
            for j in range(ww):
                down += abs(cur[j] - prev[j])
        prev, cur = cur, prev
    any_max = g_max
    if g_max < dark:
        for i in range(hh):
            for j in range(ww):
                for ch in range(3):
                    any_max = max(any_max, np.int64(image[2 * i, 2 * j, ch]))
    return g_max, any_max, across, down


@numba.njit(cache=True, nogil=True)
def label_boxes(label: np.ndarray, n_labels: int) -> tuple[np.ndarray, np.ndarray]:
    """How many pixels hold each label 0 .. n_labels - 1 (``cv2.calcHist``'s counts) and, for
    each label 1 .. n_labels - 1, the bounding box (x, y, w, h) of its pixels, as
    ``cv2.boundingRect`` gives it for the label's mask (zeros when absent)."""
    h, w = label.shape
    counts = np.zeros(n_labels, np.int64)
    lo = np.full((n_labels, 2), np.iinfo(np.int64).max, np.int64)
    hi = np.full((n_labels, 2), -1, np.int64)
    for y in range(h):
        for x in range(w):
            v = label[y, x]
            if v < n_labels:
                counts[v] += 1
                if v > 0:
                    lo[v, 0] = min(lo[v, 0], x)
                    lo[v, 1] = min(lo[v, 1], y)
                    hi[v, 0] = max(hi[v, 0], x)
                    hi[v, 1] = max(hi[v, 1], y)
    boxes = np.zeros((n_labels, 4), np.int64)
    for v in range(1, n_labels):
        if counts[v] > 0:
            boxes[v, 0], boxes[v, 1] = lo[v, 0], lo[v, 1]
            boxes[v, 2], boxes[v, 3] = hi[v, 0] - lo[v, 0] + 1, hi[v, 1] - lo[v, 1] + 1
    return counts, boxes
