"""Fuse per-camera blobs into one egocentric panorama: one candidate per physical object.

Parts of one colour whose angular extents overlap (cameras that see the same object) or touch
at a camera seam (an object split between two images) are merged into one candidate.
Bearings are assumed not to wrap through 180 degrees (the rig's blind spot sits behind).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from perception.blobs import Blob

# Parts closer than this (deg) across a seam are one object: about a pixel at 160 px width.
SEAM_TOL_DEG = 1.5


@dataclass(frozen=True)
class Candidate:
    """One object in the panorama, merged from one or more blobs of the same colour."""

    colour: str
    parts: tuple[Blob, ...]
    bearing_hi_deg: float
    bearing_lo_deg: float
    cut_hi: bool          # the left edge is truncated (image border with no neighbour part)
    cut_lo: bool
    col_bearing_deg: np.ndarray
    col_top_tan: np.ndarray
    col_bottom_tan: np.ndarray
    width_px: float       # in the units of the widest part's camera
    height_px: float
    fill: float
    fx: float

    def column_nearest(self, bearing_deg: float) -> int:
        """Index of the column whose centre is nearest ``bearing_deg``."""
        return int(np.abs(self.col_bearing_deg - bearing_deg).argmin())


def _merge(parts: list[Blob]) -> Candidate:
    hi_part = max(parts, key=lambda b: b.bearing_hi_deg)
    lo_part = min(parts, key=lambda b: b.bearing_lo_deg)
    def joined(attr: str) -> np.ndarray:     # one part (the most common case): no copy
        arrays = [getattr(p, attr) for p in parts]
        return arrays[0] if len(arrays) == 1 else np.concatenate(arrays)

    order = joined("col_bearing_deg").argsort()
    cat = lambda attr: joined(attr)[order]  # noqa: E731
    fx = max(p.fx for p in parts)
    return Candidate(
        colour=parts[0].colour, parts=tuple(parts),
        bearing_hi_deg=hi_part.bearing_hi_deg, bearing_lo_deg=lo_part.bearing_lo_deg,
        cut_hi=hi_part.cut_hi, cut_lo=lo_part.cut_lo,
        col_bearing_deg=cat("col_bearing_deg"), col_top_tan=cat("col_top_tan"),
        col_bottom_tan=cat("col_bottom_tan"),
        width_px=sum(p.width_px for p in parts), height_px=max(p.height_px for p in parts),
        fill=min(p.fill for p in parts), fx=fx)


def fuse(blobs: list[Blob]) -> list[Candidate]:
    """Group blobs by colour and merge those that overlap or meet at a seam."""
    out: list[Candidate] = []
    for colour in sorted({b.colour for b in blobs}):
        group = sorted((b for b in blobs if b.colour == colour),
                       key=lambda b: b.bearing_hi_deg, reverse=True)
        current = [group[0]]
        for blob in group[1:]:
            lo_edge = min(p.bearing_lo_deg for p in current)
            touching = blob.bearing_hi_deg >= lo_edge - SEAM_TOL_DEG
            same_camera = any(p.camera == blob.camera for p in current)
            # Within one camera, two patches are two objects; across cameras they may be one.
            seam = touching and not same_camera and (
                blob.bearing_hi_deg >= lo_edge or (blob.cut_hi and current[-1].cut_lo))
            if seam:
                current.append(blob)
            else:
                out.append(_merge(current))
                current = [blob]
        out.append(_merge(current))
    return out
