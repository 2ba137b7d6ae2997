"""Ground-truth visibility of the posts and the food from the robot's cameras (``mj_ray``).

A target counts as visible when at least one ray from the camera's optical centre to a few
points on its visible part reaches that target's geom first, and the point projects inside a
camera image. Rays skip the robot's own geoms (the geom group the World hides from its
cameras, as the renderer does); ``mj_ray`` also skips geoms whose material is transparent,
so the food, invisible except while rendering, is made opaque for the duration of the test.

The field-of-view test is separate (``in_field``): a target counts only when its whole
angular extent lies inside the rig's 320-degree field minus ``FIELD_MARGIN_DEG`` at each
blind-spot edge, because a target cut by the blind spot is only partly in view.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from perception.camera import CameraModel, bearing_to_u
from perception.colour import FOOD_COLOUR
from perception.compass import wrap_deg
from tamwg_mj.geometry import FIELD_OF_VIEW_DEG
from tamwg_mj.sim import names
from tamwg_mj.sim._mujoco import mujoco
from tamwg_mj.sim.mjcf_builder import ROBOT_GEOM_GROUP
from tamwg_mj.sim.world import World

FIELD_MARGIN_DEG = 1.0      # beyond the target's own half-width, at each blind-spot edge
POST_HEIGHT_FRACTIONS = (0.2, 0.5, 0.8, 0.97)   # sample heights on a post (of its height)
# Offsets across the line of sight (of the radius): the rims count, so a target whose edge
# alone shows beside the blind spot is unobstructed (a sighting of it is not a false one).
LATERAL_FRACTIONS = (0.0, -0.6, 0.6, -0.95, 0.95)


@dataclass(frozen=True)
class TargetTruth:
    """What the simulator says about one target (a post by colour, or the food)."""

    name: str
    bearing_deg: float       # robot-frame, CCW positive, of the target's axis
    distance_m: float        # robot centre to the target's axis
    half_width_deg: float    # angular half-width of the cylinder
    in_field: bool           # whole extent inside the field minus the margin
    unobstructed: bool       # some ray reaches it first, inside an image

    @property
    def visible(self) -> bool:
        return self.in_field and self.unobstructed


def _group_mask() -> np.ndarray:
    mask = np.ones(mujoco.mjNGROUP, dtype=np.uint8)
    mask[ROBOT_GEOM_GROUP] = 0   # the robot does not see (or get blocked by) itself
    return mask


def _in_image(cams: tuple[CameraModel, ...], bearing_deg: float, tan_elev: float) -> bool:
    """Does a direction project inside some camera image (strictly inside its borders)?"""
    for cam in cams:
        rel = wrap_deg(bearing_deg - cam.yaw_deg)
        if abs(rel) >= cam.hfov_deg / 2:
            continue
        u = float(bearing_to_u(cam, bearing_deg))
        # Elevation in camera coordinates: y/z = tan_elev * sqrt(1 + x^2).
        xn = (u - cam.cx) / cam.fx
        v = cam.cy - cam.fy * tan_elev * math.sqrt(1.0 + xn * xn)
        if 0.0 < u < cam.width and 0.0 < v < cam.height:
            return True
    return False


class Visibility:
    """Visibility tests against a World's current state (robot pose, food placement)."""

    def __init__(self, world: World) -> None:
        self.world = world
        m = world.model
        self._groups = _group_mask()
        self._cam_id = m.camera(world.cameras[0].name).id
        self._post_geoms = {p.colour: m.geom(names.post_geom(p.colour)).id
                            for p in world.maze.posts}
        self._food_geom = m.geom(names.FOOD_GEOM).id
        self._food_mat = m.material(names.FOOD_MATERIAL).id
        self._hit = np.zeros(1, dtype=np.int32)

    def _ray_hits(self, origin: np.ndarray, point: np.ndarray, geom: int) -> bool:
        vec = point - origin
        mujoco.mj_ray(self.world.model, self.world.data, origin, vec, self._groups, 1, -1,
                      self._hit)
        return int(self._hit[0]) == geom

    def _target(self, name: str, x: float, y: float, radius: float, height: float,
                geom: int, fractions: tuple[float, ...]) -> TargetTruth:
        d = self.world.data
        origin = np.array(d.cam_xpos[self._cam_id], dtype=float)
        rx, ry, heading = self.world.true_pose
        dist = math.hypot(x - rx, y - ry)
        bearing = wrap_deg(math.degrees(math.atan2(y - ry, x - rx)) - heading)
        half = math.degrees(math.asin(min(1.0, radius / max(dist, 1e-9))))
        in_field = abs(bearing) + half + FIELD_MARGIN_DEG <= FIELD_OF_VIEW_DEG / 2
        # Sample points across the line of sight (so a post half behind a corner still counts).
        ux, uy = (x - origin[0]) / max(dist, 1e-9), (y - origin[1]) / max(dist, 1e-9)
        reached = False
        for f in fractions:
            z = f * height
            for lat in LATERAL_FRACTIONS:
                px, py = x - uy * lat * radius, y + ux * lat * radius
                point = np.array([px, py, z])
                horiz = math.hypot(px - origin[0], py - origin[1])
                b = wrap_deg(math.degrees(math.atan2(py - origin[1], px - origin[0])) - heading)
                if not _in_image(self.world.cameras, b, (z - origin[2]) / max(horiz, 1e-9)):
                    continue
                if self._ray_hits(origin, point, geom):
                    reached = True
                    break
            if reached:
                break
        return TargetTruth(name, bearing, dist, half, in_field, reached)

    def posts(self) -> dict[str, TargetTruth]:
        """Truth for every post, by colour."""
        return {p.colour: self._target(p.colour, p.x, p.y, p.radius, p.height,
                                       self._post_geoms[p.colour], POST_HEIGHT_FRACTIONS)
                for p in self.world.maze.posts}

    def food(self) -> TargetTruth | None:
        """Truth for the food, or None when none is placed."""
        xy = self.world.food_xy
        if xy is None:
            return None
        m, maze = self.world.model, self.world.maze
        alpha = float(m.mat_rgba[self._food_mat, 3])
        m.mat_rgba[self._food_mat, 3] = 1.0   # mj_ray skips transparent materials
        try:
            return self._target(FOOD_COLOUR, xy[0], xy[1], maze.food_radius, maze.food_height,
                                self._food_geom, (0.5, 0.9))
        finally:
            m.mat_rgba[self._food_mat, 3] = alpha
