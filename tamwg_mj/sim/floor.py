"""The floor of a run: what its physics and its renders cost with nothing around them.

``tamwg bench`` measures it in its own process, in slices between the run's trials (a
``FloorMeter``): after each trial, bare ``mj_step`` calls for the trial's simulated time (the
robot turning in place on its wheels, so the contacts are a run's) and bare renders of the
three cameras, one set per decision. The machine's speed moves by tens of per cent within
minutes here; a slice taken beside each trial sees the speed the trial saw, where one floor
taken before or after the run did not.
"""

from __future__ import annotations

import time

from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.config.robot import RobotConfig
from tamwg_mj.sim._mujoco import mujoco
from tamwg_mj.sim.world import World

CHUNK = 1000      # mj_step calls per Python call


class FloorMeter:
    """Bare physics and renders in a world of its own, measured in slices and summed."""

    def __init__(self, maze: MazeConfig, robot: RobotConfig, *, render: bool = True) -> None:
        self.world = World(maze, robot)
        self.render = render
        self.physics_s = 0.0
        self.render_s = 0.0
        self.steps = 0
        self.render_sets = 0
        self._sim_time_s = 0.0
        self.world.step(0.1, -0.1)         # the wheels turning: a run's contacts
        if render:
            self.world.render()            # the GL context and buffers: start-up, not a slice

    def measure(self, sim_time_s: float, renders: int) -> tuple[float, float]:
        """One slice: bare steps up to ``sim_time_s`` more simulated seconds (rounded on the
        running total, so the slices add up to the whole run's steps) and ``renders`` sets of
        renders; its (physics, render) seconds."""
        m, d = self.world.model, self.world.data
        self._sim_time_s += sim_time_s
        steps = max(0, round(self._sim_time_s / m.opt.timestep) - self.steps)
        sets = renders if self.render else 0
        physics = render = 0.0          # (a part with nothing to do is not timed: 0, not 1e-7)
        if steps:
            t0 = time.perf_counter()
            done = 0
            while done < steps:
                n = min(CHUNK, steps - done)
                mujoco.mj_step(m, d, nstep=n)
                done += n
            physics = time.perf_counter() - t0
        if sets:
            t1 = time.perf_counter()
            for _ in range(sets):
                self.world.render()
            render = time.perf_counter() - t1
        self.steps += steps
        self.render_sets += sets
        self.physics_s += physics
        self.render_s += render
        return physics, render

    def close(self) -> None:
        self.world.close()

    def __enter__(self) -> FloorMeter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
