"""Frame sanity checks: a frame that is missing, black, noise or malformed is not looked at."""

from __future__ import annotations

import numpy as np

from perception.camera import CameraModel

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
    sub = image[::2, ::2]       # half the pixels decide as well as all of them
    if int(sub.max()) < BLACK_MAX:
        return "black_frame"
    grey = sub[..., 1].astype(np.int16)
    diff = float(np.abs(np.diff(grey, axis=1)).mean() + np.abs(np.diff(grey, axis=0)).mean()) / 2
    if diff > NOISE_MEAN_DIFF:
        return "noise_frame"
    return None
