"""Landmark posts and food from fused colour candidates: bearing, distance, confidence.

Distance cues (both honest, both from the visible part):
- apparent angular width of a cylinder of radius r: d = r / sin(width / 2);
- posts: elevation of the top rim above the camera, d = (H - h_cam) / tan(elev) + r (the rim's
  nearest point, seen at the blob's central column, is at d - r); the bottom is behind walls;
- food: depression of its bottom edge on the floor, d = h_cam / tan(depression) + r.
Cues are fused by inverse variance from one-pixel quantisation; a blob whose cues disagree is
not the object (wrong size/shape) and is dropped: an unsure sighting is absent, never mislabelled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from perception.fusion import Candidate

PX_SIGMA_WIDTH = 0.41     # std of a width from two independently quantised edges (px)
PX_SIGMA_EDGE = 0.29      # std of one quantised edge (px)
CUE_AGREEMENT = 0.30      # relative disagreement beyond which cues are not one object


@dataclass(frozen=True)
class CylinderSpec:
    """What the detector knows of an object: radius, height of its top, camera height."""

    radius: float
    top_height: float
    camera_height: float


@dataclass(frozen=True)
class Estimate:
    """A fused estimate for one candidate."""

    bearing_deg: float
    distance_m: float
    rel_sigma: float
    confidence: float


def _width_cue(c: Candidate, r: float) -> tuple[float, float] | None:
    """(distance, sigma) from the angular width, when neither edge is truncated."""
    if c.cut_hi or c.cut_lo:
        return None
    half = math.radians(c.bearing_hi_deg - c.bearing_lo_deg) / 2
    if half <= 0 or r / math.sin(half) <= r:
        return None
    d = r / math.sin(min(half, math.pi / 2 - 1e-3))
    rel = PX_SIGMA_WIDTH / max(c.width_px, 0.5)
    return d, d * rel


def _edge_cue(c: Candidate, bearing: float, rise: float, r: float,
              top: bool) -> tuple[float, float] | None:
    """(distance, sigma) from the top (or bottom) edge's elevation at the central column."""
    tans = c.col_top_tan if top else -c.col_bottom_tan
    j = c.column_nearest(bearing)
    t = tans[j]
    if not math.isfinite(t) or t <= 1e-4:
        return None
    d = rise / t + r
    sigma = rise / (t * t) * (PX_SIGMA_EDGE / c.fx)
    return d, sigma


def _fuse(cues: list[tuple[float, float]]) -> tuple[float, float]:
    # Inverse-variance weights, summed in order (what np.sum does with one or two terms).
    w = [1.0 / max(s, 1e-6) ** 2 for _, s in cues]
    total_w = sum(w[1:], w[0])
    d = sum((wi * di for wi, (di, _) in zip(w[1:], cues[1:])), w[0] * cues[0][0]) / total_w
    return float(d), float(1.0 / math.sqrt(total_w))


def estimate(c: Candidate, spec: CylinderSpec, top_edge: bool) -> Estimate | None:
    """Bearing and distance of a candidate cylinder, or None when it is not that object."""
    r = spec.radius
    rise = (spec.top_height - spec.camera_height) if top_edge else spec.camera_height
    mid = (c.bearing_hi_deg + c.bearing_lo_deg) / 2
    width = _width_cue(c, r)
    edge = _edge_cue(c, mid, rise, r, top_edge)
    truncated = c.cut_hi or c.cut_lo
    if truncated:
        if edge is None:
            return None
        # One edge is true: the centre lies half the cylinder's angular width inside it.
        half = math.degrees(math.asin(min(r / edge[0], 1.0)))
        mid = c.bearing_lo_deg + half if c.cut_hi else c.bearing_hi_deg - half
        if c.cut_hi and c.cut_lo:
            return None
        edge = _edge_cue(c, mid, rise, r, top_edge) or edge
    cues = [x for x in (width, edge) if x is not None]
    if not cues:
        return None
    narrowed = False
    if width is not None and edge is not None:
        disagreement = (width[0] - edge[0]) / edge[0]
        if disagreement < -CUE_AGREEMENT:
            return None              # wider than the object can be at that range
        if disagreement > CUE_AGREEMENT:
            narrowed = True          # partly hidden at a side: trust the edge only
            cues = [edge]
    d, sigma = _fuse(cues)
    if not (r < d < 50.0):
        return None
    rel = sigma / d
    conf = max(0.05, min(1.0, 1.0 - rel / 0.2))
    if truncated or narrowed:
        conf *= 0.6
    if len(cues) == 1 and edge is None:
        conf *= 0.8
    return Estimate(mid, d, rel, conf)


def plausible_post(c: Candidate) -> bool:
    """Shape test: a post seen above the walls is a filled, upright strip."""
    if c.fill < 0.6:
        return False
    if c.cut_hi or c.cut_lo:
        return c.height_px >= 3
    return c.height_px >= max(3.0, 1.2 * c.width_px)


def plausible_food(c: Candidate) -> bool:
    """Shape test: the food cylinder is about as tall as it is wide."""
    if c.fill < 0.6 or c.height_px < 2:
        return False
    if c.cut_hi or c.cut_lo:
        return True
    return 0.3 * c.width_px <= c.height_px <= 3.0 * c.width_px + 2
