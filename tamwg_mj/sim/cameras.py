"""Camera and rangefinder geometry: the spec perception is written against. No MuJoCo here.

Cameras: ``cam_front``, ``cam_left``, ``cam_right`` at the robot centre, ``camera_height_m``
above the floor, looking horizontally, yaw offsets 0, +106.667, -106.667 deg (left = CCW),
each with a horizontal FOV of 106.667 deg: together the rat's 320 deg, a 40 deg blind spot
behind.

Pinhole model in continuous image coordinates (the convention of perception/camera.py):
column j spans u in [j, j + 1), its centre is u = j + 0.5; rows likewise, row 0 at the top.
    fx = fy = (W / 2) / tan(hfov / 2),  cx = W / 2,  cy = H / 2,
so a point at camera-frame (right, down, forward) = (X, Y, Z) projects to
u = cx + fx X / Z, v = cy + fy Y / Z, and bearing = yaw_deg - atan((u - cx) / fx).
MuJoCo's vertical FOV follows: fovy = 2 atan((H / 2) / fy).

Rangefinders: ``range_cameras`` cameras of ``range_rays / range_cameras`` x 1 pixels, yaws
evenly spaced from 0, each hfov = 360 / range_cameras; a camera rangefinder casts one ray
through each pixel centre, so ray i of a camera has bearing yaw - atan((i + 0.5 - N/2) / f)
with f = (N / 2) / tan(hfov / 2) (pixel 0 is the leftmost, most counter-clockwise).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from perception.camera import CameraModel, default_cameras
from perception.compass import wrap_deg
from tamwg_mj.config.robot import RobotConfig

# One record type for the cameras, shared with the detectors: the World hands perception
# exactly the CameraModel it consumes (same fields: name, yaw_deg, hfov_deg, width, height,
# fx, fy, cx, cy, height_m).
CameraInfo = CameraModel


def camera_infos(robot: RobotConfig) -> tuple[CameraInfo, ...]:
    """The three RGB cameras, in the order front, left, right."""
    return default_cameras(robot.camera_width, robot.camera_height, robot.camera_height_m)


def fovy_deg(cam: CameraInfo) -> float:
    """MuJoCo's vertical field of view for a camera's intrinsics."""
    return math.degrees(2 * math.atan((cam.height / 2) / cam.fy))


@dataclass(frozen=True)
class RangeCameraSpec:
    """One rangefinder camera: ``pixels`` x 1 rays over ``hfov_deg`` around ``yaw_deg``."""

    name: str
    yaw_deg: float
    hfov_deg: float
    pixels: int

    @property
    def focal(self) -> float:
        return (self.pixels / 2) / math.tan(math.radians(self.hfov_deg) / 2)

    @property
    def fovy_deg(self) -> float:
        return math.degrees(2 * math.atan(0.5 / self.focal))

    def ray_bearings_deg(self) -> np.ndarray:
        """Bearing of each ray (pixel order), relative to the robot heading, unwrapped."""
        offsets = np.arange(self.pixels) + 0.5 - self.pixels / 2
        return self.yaw_deg - np.degrees(np.arctan(offsets / self.focal))


def range_camera_specs(robot: RobotConfig) -> tuple[RangeCameraSpec, ...]:
    """The rangefinder cameras ``range_0`` ... in sensor order."""
    n = robot.range_cameras
    span = 360.0 / n
    return tuple(RangeCameraSpec(name=f"range_{k}", yaw_deg=k * span, hfov_deg=span,
                                 pixels=robot.range_rays // n) for k in range(n))


def range_ray_bearings_deg(robot: RobotConfig) -> np.ndarray:
    """Bearings of all rays in sensor-data order, wrapped to [-180, 180)."""
    raw = np.concatenate([spec.ray_bearings_deg() for spec in range_camera_specs(robot)])
    return np.array([wrap_deg(float(a)) for a in raw])
