"""Food and water in the MuJoCo maze: mocap bodies moved in at a trial's start and parked far
out of view when absent or consumed. Their materials are invisible (alpha 0) except while
the World renders, so the rangefinders never see them."""

from __future__ import annotations

import math

import mujoco


class Resource:
    """One consumable the robot reaches and takes (food or water)."""

    def __init__(self, model: mujoco.MjModel, body: str, material: str,
                 parked: tuple[float, float, float]) -> None:
        self.mocap = int(model.body_mocapid[model.body(body).id])
        self.material = model.material(material).id
        self.parked = parked
        self.xy: tuple[float, float] | None = None
        self.taken = False

    def place(self, data: mujoco.MjData, xy: tuple[float, float] | None) -> None:
        """Put it at ``xy`` (None: none this trial)."""
        self.taken = False
        self.xy = None if xy is None else (float(xy[0]), float(xy[1]))
        data.mocap_pos[self.mocap] = self.parked if self.xy is None else (*self.xy, 0.0)

    def in_reach(self, x: float, y: float, radius: float) -> bool:
        return self.xy is not None and math.hypot(x - self.xy[0], y - self.xy[1]) <= radius

    def take(self, data: mujoco.MjData) -> None:
        """Consumed: it disappears."""
        self.xy, self.taken = None, True
        data.mocap_pos[self.mocap] = self.parked

    def show(self, model: mujoco.MjModel, visible: bool) -> None:
        model.mat_rgba[self.material, 3] = 1.0 if (visible and self.xy is not None) else 0.0
