"""Frame sanity checks: a frame that is missing, black, noise or malformed is not looked at."""

from __future__ import annotations

import cv2
import numpy as np

from perception.camera import CameraModel
from perception.compiled import kernels

BLACK_MAX = 24          # a frame whose brightest pixel is this dark shows nothing
NOISE_MEAN_DIFF = 25.0  # mean |neighbour difference| of a flat-shaded scene is a few levels


def frame_problem(image: object, cam: CameraModel) -> str | None:
    """The flag prefix for a frame that cannot be used ('camera_missing', 'black_frame',
    'noise_frame', 'bad_frame'), or None when it is usable."""
    if image is None:
        return "camera_missing"
    if not isinstance(image, np.ndarray) or image.dtype != np.uint8 or image.ndim != 3 \
            or image.shape[2] != 3 or image.shape[:2] != (cam.height, cam.width):
        return "bad_frame"
    kern = kernels()
    if kern is not None and image.size:     # the numbers below in one compiled pass
        g_max, any_max, across_l1, down_l1 = kern.frame_stats(image, BLACK_MAX)
        if g_max < BLACK_MAX and any_max < BLACK_MAX:
            return "black_frame"
        h, w = (image.shape[0] + 1) // 2, (image.shape[1] + 1) // 2
        across = float(across_l1) / (h * (w - 1)) if w > 1 else np.nan
        down = float(down_l1) / ((h - 1) * w) if h > 1 else np.nan
        return "noise_frame" if float(across + down) / 2 > NOISE_MEAN_DIFF else None
    # Half the pixels decide as well as all of them: every other row and column.
    grey = np.ascontiguousarray(image[::2, ::2, 1])
    # The green plane bounds the brightest pixel from below; only a dark one needs the rest.
    if int(grey.max()) < BLACK_MAX and int(image[::2, ::2].max()) < BLACK_MAX:
        return "black_frame"
    # Mean |neighbour difference| in exact integer sums (cv2.norm L1 on uint8 is exact).
    h, w = grey.shape
    across = cv2.norm(grey[:, 1:], grey[:, :-1], cv2.NORM_L1) / (h * (w - 1)) if w > 1 else np.nan
    down = cv2.norm(grey[1:], grey[:-1], cv2.NORM_L1) / ((h - 1) * w) if h > 1 else np.nan
    diff = float(across + down) / 2
    if diff > NOISE_MEAN_DIFF:
        return "noise_frame"
    return None
