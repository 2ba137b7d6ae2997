"""Landmark, food and water detection over the camera rig: frames -> sightings."""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import replace

import numpy as np

from perception.blobs import Blob, blobs_of_frame
from perception.camera import CameraModel
from perception.colour import classify
from perception.fusion import Candidate, fuse
from perception.landmarks import CylinderSpec, estimate, plausible_food, plausible_post
from perception.percept import FoodSighting, LandmarkSighting
from perception.compass import wrap_deg


def collect_blobs(frames: Mapping[str, np.ndarray], cameras: Sequence[CameraModel],
                  colours: tuple[str, ...]) -> list[Blob]:
    """Every unambiguous blob of the given colours in the usable frames."""
    blobs: list[Blob] = []
    for cam in cameras:
        image = frames.get(cam.name)
        if image is None:
            continue
        blobs.extend(blobs_of_frame(classify(image, colours), cam))
    return blobs


SEAM_MATCH_DEG = 0.5   # camera edges this close are one seam


def _covered_seams(frames: Mapping[str, np.ndarray], cameras: Sequence[CameraModel],
                   ) -> list[float]:
    """Bearings where a usable camera's left edge meets another usable camera's right edge."""
    return list(_seams_of(tuple(c for c in cameras if frames.get(c.name) is not None)))


@functools.lru_cache(maxsize=32)
def _seams_of(usable: tuple[CameraModel, ...]) -> tuple[float, ...]:
    """``_covered_seams`` of the usable cameras; cached: the rig and its usable cameras
    recur from frame to frame."""
    lefts = [c.yaw_deg + c.hfov_deg / 2 for c in usable]
    rights = [c.yaw_deg - c.hfov_deg / 2 for c in usable]
    return tuple(a for a in lefts if any(abs(wrap_deg(a - b)) < SEAM_MATCH_DEG for b in rights))


def _uncut_at_seams(c: Candidate, seams: list[float], tol_deg: float) -> Candidate:
    """A part cut at a seam whose neighbour camera shows nothing of it ends at the seam.

    Fusion has already merged any continuation in the neighbour image, so a candidate still
    cut there has its true edge within a pixel of the seam: the edge is real, not truncated.
    """
    hi = c.cut_hi and any(abs(wrap_deg(c.bearing_hi_deg - s)) < tol_deg for s in seams)
    lo = c.cut_lo and any(abs(wrap_deg(c.bearing_lo_deg - s)) < tol_deg for s in seams)
    if not (hi or lo):
        return c
    return replace(c, cut_hi=c.cut_hi and not hi, cut_lo=c.cut_lo and not lo)


def _best(cands: list[Candidate], spec: CylinderSpec, top_edge: bool, shape_ok,
          ) -> tuple[list, bool]:
    """Estimates of the candidates that pass the shape test; ambiguous when more than one."""
    found = []
    for c in cands:
        if not shape_ok(c):
            continue
        est = estimate(c, spec, top_edge)
        if est is not None:
            found.append(est)
    return found, len(found) > 1


def detect_objects(frames: Mapping[str, np.ndarray], cameras: Sequence[CameraModel],
                   posts: Mapping[str, CylinderSpec],
                   resources: Mapping[str, tuple[str, CylinderSpec]],
                   ) -> tuple[tuple[LandmarkSighting, ...], dict[str, FoodSighting],
                              tuple[str, ...]]:
    """Posts (by colour) and resources seen in the frames: (landmarks, sightings, flags).

    ``posts`` maps a post colour to its size; ``resources`` maps a resource's name ("food",
    "water") to its colour and size (only those looked for). A colour seen as two separate
    plausible objects is ambiguous and is not reported (flag ``NAME_ambiguous``).
    """
    colours = tuple(posts) + tuple(c for c, _ in resources.values())
    seams = _covered_seams(frames, cameras)
    tol = max((math.degrees(1.5 / c.fx) for c in cameras), default=1.0)
    cands = [_uncut_at_seams(c, seams, tol) for c in fuse(collect_blobs(frames, cameras, colours))]
    flags: list[str] = []
    landmarks = []
    for colour, spec in posts.items():
        found, ambiguous = _best([c for c in cands if c.colour == colour], spec, True,
                                 plausible_post)
        if ambiguous:
            flags.append(f"landmark_ambiguous:{colour}")
        elif found:
            e = found[0]
            landmarks.append(LandmarkSighting(colour, wrap_deg(e.bearing_deg), e.distance_m,
                                              e.confidence))
    sightings: dict[str, FoodSighting] = {}
    for name, (colour, spec) in resources.items():
        found, ambiguous = _best([c for c in cands if c.colour == colour], spec, False,
                                 plausible_food)
        if ambiguous:
            flags.append(f"{name}_ambiguous")
        elif found:
            e = found[0]
            sightings[name] = FoodSighting(wrap_deg(e.bearing_deg), e.distance_m, e.confidence)
    return tuple(landmarks), sightings, tuple(flags)
