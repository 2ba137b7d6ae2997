"""Colour identity by hue: one lookup turns an RGB frame into a label image.

Posts and food are flat, fully saturated primaries; walls, floor and sky are neutral greys.
Hue survives shading and blending with greys (antialiased edges), so identity is decided by hue
alone, with a tolerance well inside half the 30-degree spacing of the palette: a hue between
two palette colours belongs to none and is never reported. Only the colours in use (the
posts of the maze and the food) are looked for.
"""

from __future__ import annotations

import colorsys
import functools
from dataclasses import dataclass

import cv2
import numpy as np

from perception.compiled import kernels


# The colours the detectors tell apart: name -> linear RGB in [0, 1], hues 30 degrees or more
# apart. Green is the food's; nothing else may be within 60 degrees of it, so no post can be
# taken for food.
COLOURS: dict[str, tuple[float, float, float]] = {
    "red": (1.0, 0.0, 0.0),          # hue 0
    "orange": (1.0, 0.5, 0.0),       # 30
    "yellow": (1.0, 1.0, 0.0),       # 60
    "green": (0.0, 1.0, 0.0),        # 120: the food
    "cyan": (0.0, 1.0, 1.0),         # 180
    "azure": (0.0, 0.5, 1.0),        # 210
    "blue": (0.0, 0.0, 1.0),         # 240
    "violet": (0.5, 0.0, 1.0),       # 270
    "magenta": (1.0, 0.0, 1.0),      # 300
    "rose": (1.0, 0.0, 0.5),         # 330
}
FOOD_COLOUR = "green"
# Water, the thirst drive's resource, is cyan: 60 degrees from the food; a maze whose rat
# looks for water may not have a cyan post (the run config refuses one).
WATER_COLOUR = "cyan"
POST_COLOURS = tuple(c for c in COLOURS if c != FOOD_COLOUR)

# OpenCV 8-bit hue is degrees / 2 (0..179).
HUE_TOL_DEG = 12.0           # a pixel belongs to a colour within this hue distance
BLOB_HUE_TOL_DEG = 6.0       # a blob's median hue must be this close (rejects near-misses)
SAT_MIN = 128                # hard mask: saturation (0..255)
VAL_MIN = 60                 # hard mask: value (0..255)
SOFT_SAT_MIN = 24            # soft coverage: faint antialiased edge pixels still count


def nominal_hue_deg(colour: str) -> float:
    """Hue (deg) of a palette colour."""
    r, g, b = COLOURS[colour]
    return colorsys.rgb_to_hsv(r, g, b)[0] * 360.0


@dataclass(frozen=True)
class ColourFrame:
    """One frame classified: hard labels (0 = none, k = 1 + index into ``colours``) plus the
    HSV planes from which blob windows derive their soft coverage."""

    colours: tuple[str, ...]
    label: np.ndarray        # uint8 HxW, saturated, bright pixels of a palette hue
    hue_label: np.ndarray    # uint8 HxW, palette hue regardless of saturation
    hsv: np.ndarray          # uint8 HxWx3 (OpenCV: hue in degrees / 2)

    def window(self, k: int, y0: int, y1: int, x0: int, x1: int,
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(soft mask of colour k, chroma 0..255, hue deg) over rows y0:y1, cols x0:x1."""
        soft, chroma = self.soft_chroma(k, y0, y1, x0, x1)
        return soft, chroma, self.hsv[y0:y1, x0:x1, 0].astype(np.float32) * 2.0

    def soft_chroma(self, k: int, y0: int, y1: int, x0: int, x1: int,
                    ) -> tuple[np.ndarray, np.ndarray]:
        """``window`` without the hue: (soft mask of colour k, chroma 0..255)."""
        return soft_chroma(self.hsv[y0:y1, x0:x1], self.hue_label[y0:y1, x0:x1] == k)


def soft_chroma(hsv: np.ndarray, hue_match: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(soft mask, chroma 0..255) of HSV pixels where ``hue_match`` (their hue is the
    colour's): the soft mask also needs SOFT_SAT_MIN of saturation."""
    sat, val = hsv[..., 1], hsv[..., 2]
    soft = hue_match & (sat >= SOFT_SAT_MIN)     # (a new mask: the caller's is left alone)
    # (the float32 product of two bytes is exact: as the product of their float32 copies)
    chroma = np.multiply(sat, val, dtype=np.float32)
    chroma /= 255.0
    return soft, chroma


def _hue_lut(colours: tuple[str, ...]) -> np.ndarray:
    """256-entry lookup: OpenCV hue -> 1 + colour index, 0 when no colour is close enough."""
    lut = np.zeros(256, dtype=np.uint8)
    hues = np.arange(180) * 2.0
    for k, name in enumerate(colours):
        diff = np.abs((hues - nominal_hue_deg(name) + 180.0) % 360.0 - 180.0)
        lut[:180][diff <= HUE_TOL_DEG] = k + 1
    return lut


_LUT_CACHE: dict[tuple[str, ...], np.ndarray] = {}


def classify(image: np.ndarray, colours: tuple[str, ...]) -> ColourFrame:
    """Label every pixel of an RGB uint8 frame with the palette colour its hue matches."""
    lut = _LUT_CACHE.get(colours)
    if lut is None:
        lut = _LUT_CACHE.setdefault(colours, _hue_lut(colours))
    hsv = cv2.cvtColor(image, cv2.COLOR_RGB2HSV)
    kern = kernels()
    if kern is not None:        # both labels in one pass over the pixels
        label, hue_label = kern.colour_labels(hsv, lut, SAT_MIN, VAL_MIN)
        return ColourFrame(colours, label, hue_label, hsv)
    hue_label = cv2.LUT(cv2.extractChannel(hsv, 0), lut)
    # OpenCV's own passes (inRange's bounds are inclusive): a fraction of numpy's per-pixel cost.
    hard = cv2.inRange(hsv, (0, SAT_MIN, VAL_MIN), (255, 255, 255))
    label = cv2.bitwise_and(hue_label, hard)
    return ColourFrame(colours, label, hue_label, hsv)


@functools.lru_cache(maxsize=32)
def hue_distance_table(colour: str) -> np.ndarray:
    """``hue_distance_deg`` of every OpenCV 8-bit hue h (0..255; degrees 2 h, in float32 as
    ``ColourFrame.window`` gives them), by index: the same values at a lookup's cost."""
    table = hue_distance_deg(np.arange(256, dtype=np.uint8).astype(np.float32) * 2.0, colour)
    table.flags.writeable = False
    return table


def hue_distance_deg(hue_deg: np.ndarray | float, colour: str) -> np.ndarray:
    """Absolute hue distance (deg) to a palette colour, wrapped."""
    return np.abs((np.asarray(hue_deg) - nominal_hue_deg(colour) + 180.0) % 360.0 - 180.0)
