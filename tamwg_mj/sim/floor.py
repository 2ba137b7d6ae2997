"""The floor of a run: what its physics and its renders cost with nothing around them.

``tamwg bench`` measures it in its own process, right after the run (and its rates from a
sample before the run, to see the machine's speed change), and divides the run's wall time by
it (``ratio_to_floor``): bare ``mj_step`` calls for the run's simulated time
(the robot turning in place on its wheels, so the contacts are a run's), and bare renders of
the three cameras, one set per decision.
"""

from __future__ import annotations

import time

from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.config.robot import RobotConfig
from tamwg_mj.sim._mujoco import mujoco
from tamwg_mj.sim.world import World

CHUNK = 1000      # mj_step calls per Python call


def run_floor(maze: MazeConfig, robot: RobotConfig, sim_time_s: float,
              renders: int) -> dict[str, float]:
    """Seconds of bare physics for ``sim_time_s`` simulated seconds and of ``renders`` sets
    of camera renders, in ``maze`` with ``robot``."""
    with World(maze, robot) as world:
        m, d = world.model, world.data
        steps = max(0, round(sim_time_s / m.opt.timestep))
        world.step(0.1, -0.1)          # the wheels turning: a run's contacts
        t0 = time.perf_counter()
        done = 0
        while done < steps:
            n = min(CHUNK, steps - done)
            mujoco.mj_step(m, d, nstep=n)
            done += n
        physics = time.perf_counter() - t0
        if renders:
            world.render()             # the GL context and buffers: not a run's per-decision cost
        t1 = time.perf_counter()
        for _ in range(renders):
            world.render()
        render = time.perf_counter() - t1
    return {"physics_s": physics, "render_s": render, "floor_s": physics + render,
            "physics_steps": float(steps), "render_sets": float(renders)}
