"""The kinematic check world: the rat moves as in the NSL simulation.

Ideal percepts come from the maze geometry (``tamwg_mj.geometry.ideal_percept``), a decision
is carried out exactly (turn in place to the heading, then a straight move, stopped short of a
wall), and odometry is the true pose. It is the fast reference that the physics robot is
compared against; the simulated time of a decision is what the nominal robot would need.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import replace
from typing import Any, Callable, Hashable

import numpy as np

from perception.compass import wrap_deg
from tamwg_mj.config.maze import ROBOT_RADIUS, MazeConfig
from tamwg_mj.geometry import ideal_food, ideal_scene
from tamwg_mj.maze.blocks import with_blocks
from tamwg_mj.maze.rays import ray_distances
from perception.percept import Percept
from tamwg_mj.model.agent import Decision
from tamwg_mj.worlds.base import ActResult, Sensed

NOMINAL_SPEED = 0.3          # m/s, for the simulated time of a move
NOMINAL_TURN_RATE = 120.0    # deg/s
# Poses the kinematic rat stands at repeat exactly (the same start, the same moves), and what
# it perceives there is a pure function of the pose (and of where the food is): the last ones
# are kept, which makes the world ~10x faster for a learning agent (tamwg bench --env).
SCENE_CACHE = 4096


class Memo:
    """The last ``size`` results of a pure function, by key (least recently used out)."""

    def __init__(self, size: int = SCENE_CACHE) -> None:
        self.size = size
        self.items: OrderedDict[Hashable, Any] = OrderedDict()

    def get(self, key: Hashable, make: Callable[[], Any]) -> Any:
        if key in self.items:
            self.items.move_to_end(key)
            return self.items[key]
        value = self.items[key] = make()
        if len(self.items) > self.size:
            self.items.popitem(last=False)
        return value


class KinematicWorld:
    """Discrete steps in the exact maze geometry."""

    def __init__(self, maze: MazeConfig, reach_radius: float,
                 body_radius: float = ROBOT_RADIUS, look_for_food: bool = True) -> None:
        """``look_for_food`` false: food and water are never seen, only found on reaching
        them (as perception.look_for_food turns the robot's detector off)."""
        self.maze = maze
        self.look_for_food = look_for_food
        self.reach_radius = reach_radius
        self.body_radius = body_radius
        self.pose = tuple(maze.start_pose)
        self.food: tuple[float, float] | None = None
        self.water: tuple[float, float] | None = None
        self.sim_time = 0.0
        # Walls and memos per set of blocks: a block changes what is perceived at a pose.
        self._views: dict[tuple[str, ...], tuple[np.ndarray, Memo, Memo, Memo]] = {}
        self._set_blocks(())

    def _set_blocks(self, blocks: tuple[str, ...]) -> None:
        key = tuple(sorted(blocks))
        if key not in self._views:
            slabs = tuple(self.maze.layout_blocks[b] for b in key)
            self._views[key] = (with_blocks(self.maze.layout_maze.walls, slabs),
                                Memo(), Memo(), Memo())
        self.segments, self._scenes, self._food, self._free = self._views[key]

    def start_trial(self, *, food_xy: tuple[float, float] | None,
                    start_pose: tuple[float, float, float], trial: int = 1,
                    water_xy: tuple[float, float] | None = None,
                    blocks: tuple[str, ...] = ()) -> None:
        self.pose = tuple(float(v) for v in start_pose)
        self.food = None if food_xy is None else (float(food_xy[0]), float(food_xy[1]))
        self.water = None if water_xy is None else (float(water_xy[0]), float(water_xy[1]))
        self._set_blocks(blocks)

    def _reached(self, item: tuple[float, float] | None) -> bool:
        x, y, _ = self.pose
        return item is not None and math.hypot(item[0] - x, item[1] - y) <= self.reach_radius

    def _sighting(self, item: tuple[float, float] | None):
        if not self.look_for_food or item is None:
            return None
        pose = self.pose
        return self._food.get((pose, item), lambda: ideal_food(self.maze, pose, item,
                                                                self.segments))

    def sense(self) -> Sensed:
        eaten, drunk = self._reached(self.food), self._reached(self.water)
        if eaten:
            self.food = None
        if drunk:
            self.water = None
        percept = replace(self.scene(self.pose), food=self._sighting(self.food),
                          water=self._sighting(self.water))
        return Sensed(percept, self.pose, self.pose, eaten, self.sim_time, food_xy=self.food,
                      water_drunk=drunk, water_xy=self.water)

    def scene(self, pose: tuple[float, float, float]) -> Percept:
        """The percept but the food at ``pose`` (memoised: exact poses recur)."""
        return self._scenes.get(pose, lambda: ideal_scene(self.maze, pose, self.segments,
                                                          self.body_radius))

    def act(self, decision: Decision) -> ActResult:
        x, y, heading = self.pose
        new_heading = decision.heading_deg
        turn_time = abs(wrap_deg(new_heading - heading)) / NOMINAL_TURN_RATE
        t = math.radians(new_heading)
        free = self._free.get((x, y, t), lambda: float(
            ray_distances(self.segments, x, y, np.array([t]))[0]))
        dist = max(0.0, min(decision.displacement_m, free - self.body_radius - 0.02))
        status = "done" if dist >= decision.displacement_m - 1e-9 else "blocked"
        self.pose = (x + dist * math.cos(t), y + dist * math.sin(t), wrap_deg(new_heading))
        elapsed = turn_time + dist / NOMINAL_SPEED
        self.sim_time += elapsed
        return ActResult(status, dist, elapsed)

    def close(self) -> None:
        pass
