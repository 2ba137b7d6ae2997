"""Landmark and food detection over the camera rig: frames -> sightings."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from perception.blobs import Blob, blobs_of_colour
from perception.camera import CameraModel
from perception.colour import classify
from perception.fusion import Candidate, fuse
from perception.landmarks import CylinderSpec, estimate, plausible_food, plausible_post
from perception.percept import FoodSighting, LandmarkSighting
from tamwg_mj.config.maze import wrap_deg


def collect_blobs(frames: Mapping[str, np.ndarray], cameras: Sequence[CameraModel],
                  colours: tuple[str, ...]) -> list[Blob]:
    """Every unambiguous blob of the given colours in the usable frames."""
    blobs: list[Blob] = []
    for cam in cameras:
        image = frames.get(cam.name)
        if image is None:
            continue
        frame = classify(image, colours)
        for colour in colours:
            blobs.extend(blobs_of_colour(frame, cam, colour))
    return blobs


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
                   posts: Mapping[str, CylinderSpec], food: CylinderSpec | None,
                   food_colour: str = "green",
                   ) -> tuple[tuple[LandmarkSighting, ...], FoodSighting | None, tuple[str, ...]]:
    """Posts (by colour) and food seen in the frames: (landmarks, food, flags).

    ``posts`` maps a post colour to its size; ``food`` is None when no food is looked for.
    A colour seen as two separate plausible objects is ambiguous and is not reported.
    """
    colours = tuple(posts) + ((food_colour,) if food is not None else ())
    cands = fuse(collect_blobs(frames, cameras, colours))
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
    food_sighting = None
    if food is not None:
        found, ambiguous = _best([c for c in cands if c.colour == food_colour], food, False,
                                 plausible_food)
        if ambiguous:
            flags.append("food_ambiguous")
        elif found:
            e = found[0]
            food_sighting = FoodSighting(wrap_deg(e.bearing_deg), e.distance_m, e.confidence)
    return tuple(landmarks), food_sighting, tuple(flags)

