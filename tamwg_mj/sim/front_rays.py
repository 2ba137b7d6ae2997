"""The rangefinder rays within a cone, cast on their own: the motion executor's range check.

The camera rangefinders cast one ray per pixel through the pixel's centre, all 64 of them in
MuJoCo's sensor stage (after a whole ``mj_forward``), which costs about a control period's
physics. The executor only asks for the shortest range within a few degrees of straight ahead
or behind, so it casts only those rays, the same rays through the same geometry
(``tests/test_front_rays.py`` checks them against the sensor's fan to 1e-12 m): the bodies'
poses for the state now (``mj_kinematics``, ``mj_camlight``) and one ``mj_multiRay``.
"""

from __future__ import annotations

import math

import numpy as np

from tamwg_mj.sim._mujoco import mujoco


class FrontRays:
    """Casts the subset of the range fan whose bearings lie within a cone."""

    def __init__(self, model: mujoco.MjModel, camera_names: list[str],
                 bearings_deg: np.ndarray) -> None:
        """``camera_names``: the rangefinder cameras in sensor order; ``bearings_deg``: each
        ray's bearing in that same (unsorted) order."""
        self._cam: list[int] = []
        local: list[np.ndarray] = []
        for name in camera_names:
            cam = model.camera(name)
            width, height = (int(v) for v in model.cam_resolution[cam.id])
            half_tan = math.tan(math.radians(float(model.cam_fovy[cam.id])) / 2)
            for i in range(width):
                # The pixel centre's direction in the camera frame (the camera looks down -z).
                u = ((i + 0.5) / width * 2 - 1) * half_tan * width / height
                d = np.array([u, 0.0, -1.0])
                local.append(d / np.linalg.norm(d))
                self._cam.append(cam.id)
        self._local = np.array(local)
        self._bearings = np.asarray(bearings_deg, dtype=float)
        self._body = int(model.cam_bodyid[self._cam[0]]) if self._cam else -1
        self._cones: dict[tuple, tuple] = {}

    def _cone(self, bearing_deg: float, cone_deg: float) -> tuple[np.ndarray, list]:
        """The cone's bearings and, per camera, (camera id, its rays' local directions,
        distance and geom buffers), made once per cone."""
        key = (bearing_deg, cone_deg)
        if key not in self._cones:
            # The same selection as observation.range_toward over the whole fan.
            off = (self._bearings - bearing_deg + 180.0) % 360.0 - 180.0
            idx = np.flatnonzero(np.abs(off) <= cone_deg)
            groups = []
            for cam in dict.fromkeys(self._cam[i] for i in idx):
                rays = idx[[self._cam[i] == cam for i in idx]]
                groups.append((cam, self._local[rays], np.empty(rays.size),
                               np.empty(rays.size, dtype=np.int32)))
            self._cones[key] = (self._bearings[idx], groups)
        return self._cones[key]

    def packed(self, bearing_deg: float, cone_deg: float) -> tuple[np.ndarray, ...]:
        """The cone's rays as flat arrays for the compiled move loop (sim/drive_loops.py):
        each camera's id, where its rays start (and the end), the rays' local directions
        and their bearings, in ``cast``'s order."""
        key = ("packed", float(bearing_deg), float(cone_deg))
        if key not in self._cones:
            bearings, groups = self._cone(float(bearing_deg), float(cone_deg))
            cams = np.array([g[0] for g in groups], dtype=np.int64)
            starts = np.cumsum([0] + [len(g[1]) for g in groups]).astype(np.int64)
            local = np.concatenate([g[1] for g in groups]) if groups else np.zeros((0, 3))
            self._cones[key] = (cams, starts, np.ascontiguousarray(local, dtype=float),
                                np.ascontiguousarray(bearings, dtype=float))
        return self._cones[key]

    def cast(self, model: mujoco.MjModel, data: mujoco.MjData, bearing_deg: float,
             cone_deg: float) -> tuple[np.ndarray, np.ndarray]:
        """(ranges, bearings) of the rays within ``cone_deg`` of ``bearing_deg``, for the state
        in ``data`` now; a ray that hits nothing reads -1, as the sensor's do."""
        bearings, groups = self._cone(float(bearing_deg), float(cone_deg))
        if not groups:
            return np.zeros(0), bearings
        mujoco.mj_kinematics(model, data)
        mujoco.mj_camlight(model, data)
        out = []
        for cam, local, dist, geom in groups:
            vec = (local @ data.cam_xmat[cam].reshape(3, 3).T).ravel()
            mujoco.mj_multiRay(model, data, data.cam_xpos[cam], vec, None, 1, self._body, geom,
                               dist, None, dist.size, mujoco.mjMAXVAL)
            out.append(dist.copy())
        return (out[0] if len(out) == 1 else np.concatenate(out)), bearings
