"""Connected components of one colour's pixels as a compiled loop: what
``cv2.connectedComponentsWithStats`` (8-connectivity) gives for that colour's mask in its
bounding box, labels and stats alike, without making the mask or crossing into OpenCV for a
box of a few hundred pixels.

OpenCV labels by 2 x 2 blocks (Bolelli's and Grana's algorithms), so its components are
numbered in the order of each one's first block in block-raster order, not of its first pixel;
this loop labels pixel by pixel with union-find and then numbers the components that way.
``tests/test_perception_fast_paths.py`` checks it against OpenCV on random masks.
"""

from __future__ import annotations

import numba
import numpy as np

_INT32_MAX = 2147483647


@numba.njit(cache=True, nogil=True)
def _root(parent: np.ndarray, x: int) -> int:
    while parent[x] != x:
        parent[x] = parent[parent[x]]       # path halving
        x = parent[x]
    return x


@numba.njit(cache=True, nogil=True)
def components(label: np.ndarray, k: int, ox: int, oy: int, bw: int, bh: int,
               ) -> tuple[int, np.ndarray, np.ndarray]:
    """The 8-connected components of ``label == k`` in the box (ox, oy, bw, bh): their
    count with the background, the (bh, bw) int32 label image and the (n, 5) int32 stats
    (left, top, width, height, area), as OpenCV numbers and fills them."""
    lab = np.zeros((bh, bw), np.int32)
    # a new provisional label needs a gap before it in its row: at most one in two pixels
    parent = np.empty(bh * ((bw + 1) // 2) + 1, np.int64)
    parent[0] = 0
    nxt = 1
    for y in range(bh):
        for x in range(bw):
            if label[oy + y, ox + x] != k:
                continue
            best = 0
            for dy, dx in ((0, -1), (-1, -1), (-1, 0), (-1, 1)):     # the pixels seen before
                yy, xx = y + dy, x + dx
                if yy >= 0 and 0 <= xx < bw and lab[yy, xx] != 0:
                    r = _root(parent, lab[yy, xx])
                    if best == 0:
                        best = r
                    elif r != best:
                        lo, hi = min(r, best), max(r, best)
                        parent[hi] = lo
                        best = lo
            if best == 0:
                parent[nxt] = nxt
                best = nxt
                nxt += 1
            lab[y, x] = best
    # Number the components by their first 2 x 2 block, in block-raster order.
    first = np.full(nxt, np.iinfo(np.int64).max, np.int64)
    blocks_per_row = (bw + 1) // 2
    for y in range(bh):
        for x in range(bw):
            v = lab[y, x]
            if v:
                r = _root(parent, v)
                first[r] = min(first[r], (y // 2) * blocks_per_row + x // 2)
    roots = np.empty(nxt, np.int64)
    n_roots = 0
    for v in range(1, nxt):
        if _root(parent, v) == v:
            roots[n_roots] = v
            n_roots += 1
    keys = np.empty(n_roots, np.int64)
    for i in range(n_roots):
        keys[i] = first[roots[i]]
    order = np.argsort(keys)         # distinct keys: one component a block (8-connectivity)
    final = np.zeros(nxt, np.int32)
    for i in range(n_roots):
        final[roots[order[i]]] = i + 1
    stats = np.zeros((n_roots + 1, 5), np.int32)
    lo_xy = np.full((n_roots + 1, 2), _INT32_MAX, np.int64)
    hi_xy = np.full((n_roots + 1, 2), -1, np.int64)
    for y in range(bh):
        for x in range(bw):
            v = lab[y, x]
            f = final[_root(parent, v)] if v else 0
            lab[y, x] = f
            lo_xy[f, 0], lo_xy[f, 1] = min(lo_xy[f, 0], x), min(lo_xy[f, 1], y)
            hi_xy[f, 0], hi_xy[f, 1] = max(hi_xy[f, 0], x), max(hi_xy[f, 1], y)
            stats[f, 4] += 1
    for f in range(n_roots + 1):
        if stats[f, 4]:
            stats[f, 0], stats[f, 1] = lo_xy[f, 0], lo_xy[f, 1]
            stats[f, 2], stats[f, 3] = hi_xy[f, 0] - lo_xy[f, 0] + 1, hi_xy[f, 1] - lo_xy[f, 1] + 1
    if stats[0, 4] == 0:             # no background pixel: OpenCV's row 0 as it leaves it
        stats[0, 0], stats[0, 1] = -1, _INT32_MAX
    return n_roots + 1, lab, stats
