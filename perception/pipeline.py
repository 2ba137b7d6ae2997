"""One entry point from raw sensor arrays to a Percept; it never raises in the control loop."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import cv2
import numpy as np

from perception.camera import CameraModel, default_cameras
from perception.colour import FOOD_COLOUR, WATER_COLOUR
from perception.detect import detect_objects
from perception.frames import frame_problem
from perception.landmarks import CylinderSpec
from perception.openings import OPENING_DEPTH, ROBOT_RADIUS, detect_openings, refine_axis_offset
from perception.percept import Percept
from perception.walls import AXES

Images = Mapping[str, np.ndarray | None] | Sequence[np.ndarray | None]


def _frames_by_name(images: Images, cameras: Sequence[CameraModel]) -> dict[str, object]:
    if isinstance(images, Mapping):
        return {cam.name: images.get(cam.name) for cam in cameras}
    seq = list(images)
    return {cam.name: (seq[i] if i < len(seq) else None) for i, cam in enumerate(cameras)}


@dataclass(frozen=True)
class SceneSpec:
    """What the detectors measure against: the objects' sizes, the robot's width, and the
    directions the maze's walls run in (degrees mod 180, world frame)."""

    posts: Mapping[str, CylinderSpec] = field(default_factory=dict)   # by colour
    food: CylinderSpec | None = None
    water: CylinderSpec | None = None        # the second resource (thirst), None: not looked for
    water_colour: str = WATER_COLOUR
    half_width: float = ROBOT_RADIUS        # half the band an opening must leave free (m)
    wall_dirs_deg: tuple[float, ...] = AXES
    opening_depth: float = OPENING_DEPTH    # how far that band must be free (m)

    def wall_dirs_in_frame(self, snapped_heading_deg: float) -> tuple[float, ...]:
        """The wall directions in the frame of a robot heading along ``snapped_heading_deg``
        (a multiple of 45), in the order given (x = const lines first for the axes)."""
        out = []
        for d in self.wall_dirs_deg:
            rel = (d - snapped_heading_deg) % 180.0
            out.append(rel)
        if sorted(out) == [0.0, 90.0]:
            return AXES
        return tuple(out)


def perceive(images: Images | None, cameras: Sequence[CameraModel], ranges: np.ndarray | None,
             range_angles_deg: np.ndarray | None, scene: SceneSpec, *,
             look_for_food: bool = True, axis_offset_deg: float | None = None,
             wall_dirs_deg: tuple[float, ...] | None = None) -> Percept:
    """The Percept from one set of camera frames and one range fan.

    ``images`` maps camera name -> HxWx3 uint8 RGB (or is a sequence in ``cameras`` order);
    None means nothing was rendered (flag 'no_images'). ``axis_offset_deg`` (heading minus the
    heading snapped to 45 degrees), when known, replaces the scan's own estimate of it;
    ``wall_dirs_deg`` the walls' directions in the robot's snapped frame (default: the scene's,
    as for a robot heading east).
    Unusable inputs degrade to a partial percept with flags, never to an exception.
    """
    if not isinstance(scene, SceneSpec):     # a caller's bug, not a sensor fault: say so
        raise TypeError(f"perceive() needs a SceneSpec, got {type(scene).__name__}")
    flags: list[str] = []
    landmarks, food, water = (), None, None
    try:
        if images is None:
            flags.append("no_images")
        else:
            raw = _frames_by_name(images, cameras)
            usable = {}
            for cam in cameras:
                frame = raw[cam.name]
                if isinstance(frame, np.ndarray):
                    # A view (a crop, channels reversed) would have the compiled loops build
                    # a version for its layout mid-run; a copy is what they were built for.
                    frame = np.ascontiguousarray(frame)
                problem = frame_problem(frame, cam)
                if problem is None:
                    usable[cam.name] = frame
                else:
                    flags.append(f"{problem}:{cam.name}")
            if usable and cameras:
                resources = {}
                if look_for_food and scene.food is not None:
                    resources["food"] = (FOOD_COLOUR, scene.food)
                if look_for_food and scene.water is not None:
                    resources["water"] = (scene.water_colour, scene.water)
                landmarks, seen, det_flags = detect_objects(usable, cameras, scene.posts,
                                                            resources)
                food, water = seen.get("food"), seen.get("water")
                flags.extend(det_flags)
    except Exception as exc:  # noqa: BLE001 - the control loop must keep running
        landmarks, food, water = (), None, None
        flags.append(f"vision_error:{type(exc).__name__}")
    try:
        dirs = scene.wall_dirs_deg if wall_dirs_deg is None else wall_dirs_deg
        scan = detect_openings(ranges, range_angles_deg, axis_offset_deg,
                               half_width=scene.half_width, wall_dirs_deg=dirs,
                               depth=scene.opening_depth)
    except Exception as exc:  # noqa: BLE001
        return Percept(landmarks=landmarks, food=food, water=water,
                       flags=tuple(flags) + (f"ranges_error:{type(exc).__name__}",))
    return Percept(landmarks=tuple(landmarks), food=food, water=water, openings_deg=scan.openings_deg,
                   opening_clearance_m=scan.clearance_m,
                   forward_clearance_m=scan.forward_clearance_m, ahead=scan.ahead,
                   flags=tuple(flags) + scan.flags)


def warm_up() -> None:
    """Load the compiled kernels now: one percept of a small synthetic scene (a room with a
    post, the food and a way out) runs every one of them, so that the first decision costs
    what the others do. ``perception.numeric.kernels`` calls this on first use."""
    cams = default_cameras()
    img = np.full((cams[0].height, cams[0].width, 3), 128, np.uint8)
    img[cams[0].height // 2:] = 90
    img[20:70, 60:70] = (255, 0, 0)
    img[75:90, 100:115] = (0, 255, 0)
    angles = np.arange(-180.0, 180.0, 360.0 / 64)
    t = np.radians(angles)
    with np.errstate(divide="ignore"):
        ranges = np.minimum(np.abs(1.0 / np.cos(t)), np.abs(0.6 / np.sin(t)))
    ranges[np.abs(angles) < 10.0] = 3.0
    scene = SceneSpec(posts={"red": CylinderSpec(0.05, 0.5, 0.1)},
                      food=CylinderSpec(0.05, 0.1, 0.1))
    # On one thread, so that OpenCV starts no pool here: the sweep's fork server warms up
    # with this, and a fork of a process with a pool deadlocks in its first OpenCV call that
    # touches the pool (cv2.setNumThreads waits for the worker the fork did not copy).
    threads = cv2.getNumThreads()
    cv2.setNumThreads(1)
    try:
        perceive([img] * len(cams), cams, ranges, angles, scene, axis_offset_deg=1.0)
        refine_axis_offset(ranges, angles, 0.0)     # the robot's wall compass
    finally:
        cv2.setNumThreads(threads)
