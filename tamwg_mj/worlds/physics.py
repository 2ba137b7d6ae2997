"""The physics world: the MuJoCo robot senses through cameras and rangefinders and acts through
the PD motion executor. The runner sees only the TrialWorld contract (worlds/base.py).
"""

from __future__ import annotations

import math
import time

import cv2
import numpy as np

from controllers.executor import MotionExecutor
from perception.compass import axis_offset, snapped_heading
from perception.landmarks import CylinderSpec
from perception.openings import opening_depth
from perception.pipeline import SceneSpec, perceive
from perception.wall_compass import wall_heading_correction
from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.config.robot import RobotConfig
from tamwg_mj.config.run import RunConfig
from tamwg_mj.errors import UserError
from tamwg_mj.model.agent import Decision
from tamwg_mj.worlds.base import ActResult, Sensed
from tamwg_mj.worlds.faults import OdometrySlip, faulty_images, faulty_ranges


class StageTimer:
    """Wall time spent per stage (rendering, perception, physics), for ``tamwg bench``."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {"render": 0.0, "perception": 0.0, "physics": 0.0}

    def add(self, stage: str, seconds: float) -> None:
        self.seconds[stage] = self.seconds.get(stage, 0.0) + seconds


def scene_spec(maze: MazeConfig, robot: RobotConfig, water: bool = False) -> SceneSpec:
    """What the robot's detectors measure against: post and food sizes (and the water's,
    the food's size, when ``water``: a rat with a thirst drive looks for it), its own width
    and the directions of the maze's walls."""
    cam_h = robot.camera_height_m
    posts = {p.colour: CylinderSpec(p.radius, p.height, cam_h) for p in maze.posts}
    food = CylinderSpec(maze.food_radius, maze.food_height, cam_h)
    return SceneSpec(posts, food, food if water else None,
                     half_width=robot.body_radius,
                     wall_dirs_deg=maze.layout_maze.wall_directions_deg,
                     opening_depth=opening_depth(maze.corridor_width))


class PhysicsWorld:
    """A MuJoCo maze with the wheeled robot."""

    def __init__(self, cfg: RunConfig, maze: MazeConfig | None = None) -> None:
        """The robot of ``cfg`` in ``maze`` (None: the config's ``[maze]``)."""
        from tamwg_mj.sim.world import World   # the only import of the MuJoCo layer

        self.cfg = cfg
        # OpenCV's pool wakes a second thread for every call: on 160 x 120 frames that cost
        # more system time than it saved (0.6 s of a default run's 1.5 s of perception), and
        # a sweep's other seed needs the core. The results do not depend on it.
        cv2.setNumThreads(1)
        maze = cfg.maze if maze is None else maze
        self.world = World(maze, cfg.robot)
        # The true poses since the last sense: (1, 4) rows from the reference executor,
        # (k, 4) blocks from the compiled one.
        self._path: list[np.ndarray] = []
        if cfg.control_backend == "numba":
            self.executor: MotionExecutor = self._compiled_executor()
        else:
            self.executor = MotionExecutor(self.world, cfg.controller,
                                           wheel_base_m=cfg.robot.wheel_base,
                                           on_control=self._trace)
        self.fault_rng = np.random.default_rng(np.random.SeedSequence([cfg.seed, 0, 0xFA]))
        self.slip = OdometrySlip(cfg.faults.wheel_slip)
        self.timer = StageTimer()
        self.scene = scene_spec(maze, cfg.robot, water=cfg.model.has_thirst)

    def warm_up(self) -> None:
        """Make the cameras' GL context and buffers now (a run makes them at its first
        percept): ``tamwg bench`` counts them as start-up, as its floor leaves them out."""
        if self.cfg.perception.cameras:
            self.world.render()

    def start_trial(self, *, food_xy: tuple[float, float] | None,
                    start_pose: tuple[float, float, float], trial: int,
                    water_xy: tuple[float, float] | None = None,
                    blocks: tuple[str, ...] = ()) -> None:
        # Each trial's sensor noise comes from (seed, trial): a resumed run draws the same.
        seed = int(np.random.SeedSequence([self.cfg.seed, trial]).generate_state(1)[0])
        self.world.reset(seed=seed, start_pose=start_pose)
        self._path.clear()
        self.world.set_food(food_xy)
        self.world.set_blocks(blocks)
        self.world.set_water(water_xy)
        self.fault_rng = np.random.default_rng(np.random.SeedSequence([self.cfg.seed, trial, 0xFA]))
        self.slip.reset()
        t = self.cfg.trial
        steps = t.max_trial_physics_steps or math.ceil(2 * t.max_trial_sim_s /
                                                       self.cfg.robot.timestep)
        self.world.set_limits(max_steps=steps, deadline=time.perf_counter() + t.max_trial_wall_s)

    def _compiled_executor(self) -> MotionExecutor:
        """The compiled drive loops, or a one-line error that says how to run without them."""
        try:
            from tamwg_mj.sim.compiled_executor import CompiledExecutor
            return CompiledExecutor(self.world, self.cfg.controller,
                                    wheel_base_m=self.cfg.robot.wheel_base,
                                    on_path=self._trace_rows)
        except (ImportError, OSError, AttributeError, RuntimeError) as exc:
            # (RuntimeError: numba found no writable folder for its cache)
            why = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise UserError(f"control_backend = \"numba\" cannot run here ({why}): install "
                            "numba (or give it a writable NUMBA_CACHE_DIR), or set "
                            "control_backend = \"python\" in the run config") from None

    def _trace(self, obs) -> None:
        """Keep the true pose of every control period (Sensed.path), for the recording."""
        self._path.append(np.array([[obs.sim_time_s, *self.world.true_pose]], dtype=float))

    def _trace_rows(self, rows: np.ndarray) -> None:
        """The compiled executor's path rows (sim time, x, y, yaw), as _trace keeps them (the
        executor hands over a fresh buffer each motion: kept without a copy)."""
        self._path.append(rows)

    def sense(self) -> Sensed:
        t0 = time.perf_counter()
        render = self.cfg.perception.cameras
        obs = self.world.observe(render=render)
        t1 = time.perf_counter()
        self.timer.add("render" if render else "physics", t1 - t0)
        eaten = self.world.eat() if obs.food_in_reach else False
        drunk = self.world.drink() if obs.water_in_reach else False
        faults = self.cfg.faults
        images = faulty_images(obs.images, faults, self.fault_rng) if render else None
        ranges = faulty_ranges(obs.ranges, faults, self.fault_rng) if faults.any else obs.ranges
        odom_pose = obs.odom_pose
        compass = self.cfg.robot.heading_from_walls
        if compass:
            delta = self._wall_compass(ranges, obs.range_angles_deg, odom_pose[2])
            self.world.correct_heading(delta)
            odom_pose = (odom_pose[0], odom_pose[1], odom_pose[2] + delta)
        odom = self.slip(odom_pose, self.fault_rng)
        if compass and self.slip.slip > 0:
            # The slipping wheels' heading error is what the robot believes: the walls
            # correct that belief too (as they do the gyro's drift above).
            delta = self._wall_compass(ranges, obs.range_angles_deg, odom[2])
            self.slip.error[2] += delta
            odom = (odom[0], odom[1], odom[2] + delta)
        percept = perceive(images, obs.cameras, ranges, obs.range_angles_deg, self.scene,
                           look_for_food=self.cfg.perception.look_for_food,
                           axis_offset_deg=axis_offset(odom[2]),
                           wall_dirs_deg=self.scene.wall_dirs_in_frame(snapped_heading(odom[2])))
        self.timer.add("perception", time.perf_counter() - t1)
        path = np.concatenate(self._path) if self._path else np.zeros((0, 4))
        self._path.clear()
        return Sensed(percept, odom, obs.true_pose, eaten, obs.sim_time_s,
                      images=images or None, food_xy=self.world.food_xy, ranges=ranges,
                      path=path, water_drunk=drunk, water_xy=self.world.water_xy)

    def _wall_compass(self, ranges: np.ndarray, angles: np.ndarray, heading_deg: float) -> float:
        """The correction (deg) the walls' directions in the scan give a believed heading, 0
        when they give none (gyro drift would otherwise carry the robot into the side walls
        of a long corridor)."""
        return wall_heading_correction(ranges, angles, heading_deg, self.scene.wall_dirs_deg)

    def act(self, decision: Decision) -> ActResult:
        t0 = time.perf_counter()
        res = self.executor.execute(decision.heading_deg, decision.displacement_m)
        self.timer.add("physics", time.perf_counter() - t0)
        return ActResult(res.status, res.distance_m, res.sim_time_s)

    def close(self) -> None:
        self.world.close()
