"""One entry point from raw sensor arrays to a Percept; it never raises in the control loop."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from perception.camera import CameraModel
from perception.detect import detect_objects
from perception.frames import frame_problem
from perception.landmarks import CylinderSpec
from perception.openings import detect_openings
from perception.percept import Percept
from tamwg_mj.config.maze import FOOD_COLOUR, MazeConfig

Images = Mapping[str, np.ndarray | None] | Sequence[np.ndarray | None]


def _frames_by_name(images: Images, cameras: Sequence[CameraModel]) -> dict[str, object]:
    if isinstance(images, Mapping):
        return {cam.name: images.get(cam.name) for cam in cameras}
    seq = list(images)
    return {cam.name: (seq[i] if i < len(seq) else None) for i, cam in enumerate(cameras)}


def object_specs(maze: MazeConfig, camera_height: float,
                 ) -> tuple[dict[str, CylinderSpec], CylinderSpec]:
    """Sizes of the maze's posts (by colour) and of its food, as the detector needs them."""
    posts = {p.colour: CylinderSpec(p.radius, p.height, camera_height) for p in maze.posts}
    food = CylinderSpec(maze.food_radius, maze.food_height, camera_height)
    return posts, food


def perceive(images: Images | None, cameras: Sequence[CameraModel], ranges: np.ndarray | None,
             range_angles_deg: np.ndarray | None, maze: MazeConfig, *,
             look_for_food: bool = True, axis_offset_deg: float | None = None) -> Percept:
    """The Percept from one set of camera frames and one range fan.

    ``images`` maps camera name -> HxWx3 uint8 RGB (or is a sequence in ``cameras`` order);
    None means nothing was rendered (flag 'no_images'). ``axis_offset_deg`` (heading minus the
    heading snapped to 45 degrees), when known, replaces the scan's own estimate of it.
    Unusable inputs degrade to a partial percept with flags, never to an exception.
    """
    flags: list[str] = []
    landmarks, food = (), None
    try:
        if images is None:
            flags.append("no_images")
        else:
            raw = _frames_by_name(images, cameras)
            usable = {}
            for cam in cameras:
                problem = frame_problem(raw[cam.name], cam)
                if problem is None:
                    usable[cam.name] = raw[cam.name]
                else:
                    flags.append(f"{problem}:{cam.name}")
            if usable and cameras:
                posts, food_spec = object_specs(maze, float(cameras[0].height_m))
                landmarks, food, det_flags = detect_objects(
                    usable, cameras, posts, food_spec if look_for_food else None, FOOD_COLOUR)
                flags.extend(det_flags)
    except Exception as exc:  # noqa: BLE001 - the control loop must keep running
        landmarks, food = (), None
        flags.append(f"vision_error:{type(exc).__name__}")
    try:
        scan = detect_openings(ranges, range_angles_deg, axis_offset_deg)
    except Exception as exc:  # noqa: BLE001
        return Percept(landmarks=landmarks, food=food,
                       flags=tuple(flags) + (f"ranges_error:{type(exc).__name__}",))
    return Percept(landmarks=tuple(landmarks), food=food, openings_deg=scan.openings_deg,
                   opening_clearance_m=scan.clearance_m,
                   forward_clearance_m=scan.forward_clearance_m,
                   flags=tuple(flags) + scan.flags)
