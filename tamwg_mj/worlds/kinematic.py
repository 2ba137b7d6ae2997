"""The kinematic check world: the rat moves as in the NSL simulation.

Ideal percepts come from the maze geometry (``tamwg_mj.geometry.ideal_percept``), a decision
is carried out exactly (turn in place to the heading, then a straight move, stopped short of a
wall), and odometry is the true pose. It is the fast reference that the physics robot is
compared against; the simulated time of a decision is what the nominal robot would need.
"""

from __future__ import annotations

import math

import numpy as np

from perception.compass import wrap_deg
from tamwg_mj.config.maze import ROBOT_RADIUS, MazeConfig
from tamwg_mj.geometry import ideal_percept
from tamwg_mj.maze.rays import ray_distances
from tamwg_mj.model.agent import Decision
from tamwg_mj.worlds.base import ActResult, Sensed

NOMINAL_SPEED = 0.3          # m/s, for the simulated time of a move
NOMINAL_TURN_RATE = 120.0    # deg/s


class KinematicWorld:
    """Discrete steps in the exact maze geometry."""

    def __init__(self, maze: MazeConfig, reach_radius: float,
                 body_radius: float = ROBOT_RADIUS) -> None:
        self.maze = maze
        self.reach_radius = reach_radius
        self.body_radius = body_radius
        self.segments = maze.layout_maze.walls
        self.pose = tuple(maze.start_pose)
        self.food: tuple[float, float] | None = None
        self.sim_time = 0.0

    def start_trial(self, *, food_xy: tuple[float, float] | None,
                    start_pose: tuple[float, float, float], trial: int = 1) -> None:
        self.pose = tuple(float(v) for v in start_pose)
        self.food = None if food_xy is None else (float(food_xy[0]), float(food_xy[1]))

    def sense(self) -> Sensed:
        eaten = False
        x, y, _ = self.pose
        if self.food is not None and math.hypot(self.food[0] - x, self.food[1] - y) <= \
                self.reach_radius:
            self.food, eaten = None, True
        percept = ideal_percept(self.maze, self.pose, self.food, self.segments, self.body_radius)
        return Sensed(percept, self.pose, self.pose, eaten, self.sim_time, food_xy=self.food)

    def act(self, decision: Decision) -> ActResult:
        x, y, heading = self.pose
        new_heading = decision.heading_deg
        turn_time = abs(wrap_deg(new_heading - heading)) / NOMINAL_TURN_RATE
        t = math.radians(new_heading)
        free = float(ray_distances(self.segments, x, y, np.array([t]))[0])
        dist = max(0.0, min(decision.displacement_m, free - self.body_radius - 0.02))
        status = "done" if dist >= decision.displacement_m - 1e-9 else "blocked"
        self.pose = (x + dist * math.cos(t), y + dist * math.sin(t), wrap_deg(new_heading))
        elapsed = turn_time + dist / NOMINAL_SPEED
        self.sim_time += elapsed
        return ActResult(status, dist, elapsed)

    def close(self) -> None:
        pass
