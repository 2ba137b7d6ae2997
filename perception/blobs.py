"""Coloured blobs in one camera frame, measured with sub-pixel edges in robot-frame angles.

Edges come from soft coverage: a pixel's share of the blob is its chroma over the blob's core
chroma (an antialiased edge pixel blends a saturated primary with a neutral grey, so its chroma
scales with coverage). Without antialiasing this reduces to counting pixels, still unbiased.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from perception.camera import CameraModel, column_geometry, u_to_bearing_deg
from perception.colour import (BLOB_HUE_TOL_DEG, SOFT_SAT_MIN, ColourFrame, hue_distance_table,
                               soft_chroma)
from perception.compiled import kernels
from perception.numeric import median

MIN_AREA_PX = 3
FULL_ROW_TOL_PX = 0.75   # rows this much narrower than the widest still measure the width
_GROW = np.ones((3, 3), np.uint8)   # grows a component by one pixel (8-neighbourhood)


@dataclass(frozen=True)
class Blob:
    """One connected patch of a palette colour, in robot-frame angles.

    ``bearing_hi_deg`` is the left (CCW) edge, ``bearing_lo_deg`` the right edge. ``cut_hi``/
    ``cut_lo`` say the patch touches the image's left/right border (its extent is truncated).
    Per-column arrays hold the bearing of each column centre and the tan of the elevation of the
    patch's top and bottom edges there (NaN where the patch touches the top/bottom border).
    """

    camera: str
    colour: str
    bearing_hi_deg: float
    bearing_lo_deg: float
    cut_hi: bool
    cut_lo: bool
    col_bearing_deg: np.ndarray
    col_top_tan: np.ndarray
    col_bottom_tan: np.ndarray
    width_px: float
    height_px: float
    fill: float
    fx: float


def _coverage(hsv: np.ndarray, hue_match: np.ndarray, comp_mask: np.ndarray,
              keep: np.ndarray) -> np.ndarray:
    """Soft coverage in [0, 1] over a window (its HSV pixels, where its hue is the colour's),
    0 off ``keep``: ``ColourFrame.soft_chroma``'s chroma over the component's core."""
    soft, cov = soft_chroma(hsv, hue_match)
    core_px = cov[comp_mask]
    core = median(core_px) if core_px.size else 255.0
    # 10% below the core still counts as full: mild shading must not narrow the blob.
    # (Chroma is never negative: the clip to [0, 1] is a minimum with 1, and the product
    # with the mask is 0.0 off it. All in place: these are the arrays soft_chroma made.)
    soft &= keep
    cov /= max(0.9 * core, 1.0)
    np.minimum(cov, 1.0, out=cov)
    cov *= soft
    return cov


_CENTRES = np.arange(1100) + 0.5     # index centres, for windows up to the widest image + 2


def _centres(n: int) -> np.ndarray:
    """``np.arange(n) + 0.5``."""
    return _CENTRES[:n] if n <= len(_CENTRES) else np.arange(n) + 0.5


def _edges_1d(cov: np.ndarray) -> tuple[float, float]:
    """Sub-pixel [lo, hi) extent of a step profile from its coverage sums (index units)."""
    total = float(np.add.reduce(cov))          # (ndarray.sum, minus its wrapper)
    if total <= 0:
        return 0.0, 0.0
    mid = float(np.add.reduce(cov * _centres(cov.size))) / total
    return mid - total / 2, mid + total / 2


def blobs_of_frame(frame: ColourFrame, cam: CameraModel) -> list[Blob]:
    """``blobs_of_colour`` for each of the frame's colours in turn; one histogram of the labels
    skips the colours the frame does not show (most, in most frames)."""
    n_labels = len(frame.colours) + 1
    kern = kernels()
    boxes = None
    if kern is not None and frame.label.flags.c_contiguous and frame.label.ndim == 2:
        # the counts and each colour's box in one pass: no full-frame mask per colour
        counts_arr, boxes_arr = kern.label_boxes(frame.label, n_labels)
        counts, boxes = counts_arr.tolist(), boxes_arr.tolist()
    else:
        counts = cv2.calcHist([frame.label], [0], None, [n_labels], [0, n_labels]).ravel().tolist()
    out: list[Blob] = []
    for colour in frame.colours:
        k = frame.colours.index(colour) + 1
        if counts[k] > 0:
            out.extend(_blobs(frame, cam, colour, k, None if boxes is None else boxes[k]))
    return out


def blobs_of_colour(frame: ColourFrame, cam: CameraModel, colour: str) -> list[Blob]:
    """Every connected patch of ``colour`` in the frame whose hue is unambiguous."""
    return _blobs(frame, cam, colour, frame.colours.index(colour) + 1)


def _blobs(frame: ColourFrame, cam: CameraModel, colour: str, k: int,
           box: list[int] | None = None) -> list[Blob]:
    """``blobs_of_colour`` of the colour whose label is ``k``: ``_blobs_numpy``'s blobs, each
    component's numbers from one compiled loop (``perception._image_kernels``). ``box``: the
    label's bounding box (x, y, w, h), when known (``label_boxes``)."""
    kern = kernels()
    # The kernel reads a column's geometry for each of the frame's columns, unchecked: only a
    # frame as wide as its camera goes to it (perceive checks that; a direct call may not).
    if kern is None or frame.label.ndim != 2 or frame.label.shape[1] != cam.width \
            or frame.hsv.shape != (*frame.label.shape, 3) \
            or frame.hue_label.shape != frame.label.shape:
        return _blobs_numpy(frame, cam, colour, k)
    if box is None:
        box = cv2.boundingRect(cv2.compare(frame.label, k, cv2.CMP_EQ))
    ox, oy, bw, bh = box
    if bw == 0:
        return []
    # connectedComponentsWithStats of the colour's mask in its box, compiled (_components.py)
    n, labels, stats = kern.components(frame.label, k, ox, oy, bw, bh)
    bearings, factors = column_geometry(cam)
    kept, edges, start, tans = kern.blob_measures(
        labels, ox, oy, stats, frame.hsv, frame.hue_label, k, hue_distance_table(colour),
        BLOB_HUE_TOL_DEG, MIN_AREA_PX, SOFT_SAT_MIN, FULL_ROW_TOL_PX, cam.cy, cam.fy, factors)
    w_img = frame.label.shape[1]
    out = []
    for c in np.flatnonzero(kept).tolist():
        x, y, w, h, area = stats[c].tolist()
        x = x + ox
        u_lo, u_hi = edges[c].tolist()
        b_hi, b_lo = u_to_bearing_deg(cam, np.array([u_lo, u_hi])).tolist()
        j = int(start[c])
        out.append(Blob(
            camera=cam.name, colour=colour,
            bearing_hi_deg=b_hi, bearing_lo_deg=b_lo,
            cut_hi=x == 0, cut_lo=x + w >= w_img,
            col_bearing_deg=bearings[x:x + w],
            col_top_tan=tans[0, j:j + w], col_bottom_tan=tans[1, j:j + w],
            width_px=u_hi - u_lo, height_px=float(h), fill=area / float(w * h), fx=cam.fx))
    return out


def _blobs_numpy(frame: ColourFrame, cam: CameraModel, colour: str, k: int) -> list[Blob]:
    """``_blobs`` in numpy and OpenCV (the kernel's reference)."""
    mask = cv2.compare(frame.label, k, cv2.CMP_EQ)      # 255 on colour k (OpenCV: fast)
    ox, oy, bw, bh = cv2.boundingRect(mask)
    if bw == 0:
        return []
    # Label only the region holding this colour: most of the frame is grey. A border of one
    # unlabelled pixel lets each component's window (its box plus a pixel) be cut from it.
    n, labels, stats, _ = cv2.connectedComponentsWithStats(
        mask[oy:oy + bh, ox:ox + bw], connectivity=8)
    labels = cv2.copyMakeBorder(labels, 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=0)
    h_img, w_img = mask.shape
    out = []
    bearings, factors = column_geometry(cam)
    for c in range(1, n):
        x, y, w, h, area = stats[c].tolist()
        if area < MIN_AREA_PX:
            continue
        x, y = x + ox, y + oy
        # One pixel of margin catches faint antialiased edges outside the hard mask.
        wy0, wy1 = max(y - 1, 0), min(y + h + 1, h_img)
        wx0, wx1 = max(x - 1, 0), min(x + w + 1, w_img)
        win_comp = labels[wy0 - oy + 1:wy1 - oy + 1, wx0 - ox + 1:wx1 - ox + 1] == c
        comp = win_comp[y - wy0:y - wy0 + h, x - wx0:x - wx0 + w]
        # The window's planes, copied once: numpy reads a contiguous block faster.
        hsv = np.ascontiguousarray(frame.hsv[wy0:wy1, wx0:wx1])
        if median(hue_distance_table(colour)[hsv[..., 0][win_comp]]) > BLOB_HUE_TOL_DEG:
            continue   # an off-palette hue (OpenCV: deg / 2) that merely brushes the tolerance band
        # Keep only coverage that touches the component (grow it by one pixel).
        grown = cv2.dilate(win_comp.view(np.uint8), _GROW).view(bool)
        cov = _coverage(hsv, frame.hue_label[wy0:wy1, wx0:wx1] == k, win_comp, grown)
        # Column extent from the upper half below the rim row: walls hide only the lower part.
        top = y - wy0 + (1 if h > 4 else 0)
        rows = cov[top:max(top + 1, y - wy0 + (h + 1) // 2)]
        # Of those, the rows at full width: off-axis, the rim's perspective slopes over many
        # rows (and the wall line cuts rows obliquely), and those rows are narrower.
        # (the sums and maxima below are ndarray.sum's and .max's, minus their wrappers)
        sums = np.add.reduce(rows, axis=1)
        full = sums >= np.maximum.reduce(sums) - FULL_ROW_TOL_PX
        if not full.all():
            rows = rows[full]
        # The rows' mean as ndarray.mean takes it (a float64 division by the count).
        row_mean = np.add.reduce(rows, axis=0)
        np.true_divide(row_mean, np.intp(len(rows)), out=row_mean, casting="unsafe")
        u_lo, u_hi = _edges_1d(row_mean)
        u_lo, u_hi = u_lo + wx0, u_hi + wx0
        # Per-column top/bottom edges about a reference row inside the patch.
        ref = y - wy0 + h // 2
        in_cols = slice(x - wx0, x - wx0 + w)
        v_top = (wy0 + ref - np.add.reduce(cov[:ref], axis=0))[in_cols]
        v_bot = (wy0 + ref + np.add.reduce(cov[ref:], axis=0))[in_cols]
        # tan_elevation at the column centres, its off-axis factor from the camera's table.
        tans = np.empty((2, w))                           # float64, as astype(float) gives it
        tans[0], tans[1] = v_top, v_bot
        np.subtract(cam.cy, tans, out=tans)
        tans /= cam.fy
        tans /= factors[x:x + w]
        top_tan, bot_tan = tans
        if y == 0:
            top_tan[:] = np.nan
        if y + h >= h_img:
            bot_tan[:] = np.nan
        # Columns the patch does not reach at the reference row have no edge there.
        if h > 0:
            tans[:, ~comp[h // 2, :]] = np.nan
        b_hi, b_lo = u_to_bearing_deg(cam, np.array([u_lo, u_hi])).tolist()
        out.append(Blob(
            camera=cam.name, colour=colour,
            bearing_hi_deg=b_hi, bearing_lo_deg=b_lo,
            cut_hi=x == 0, cut_lo=x + w >= w_img,
            col_bearing_deg=bearings[x:x + w],
            col_top_tan=top_tan, col_bottom_tan=bot_tan,
            width_px=u_hi - u_lo, height_px=float(h), fill=area / float(w * h), fx=cam.fx))
    return out
