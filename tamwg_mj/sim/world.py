"""The physical world: the maze and the robot in MuJoCo (the only module stepping MuJoCo).

Wheel commands are rim speeds in m/s (clipped to the actuators' range). Odometry advances once
per control period (MuJoCo steps the period's substeps in one call): distance from the
quantised encoders (through wheel radii that carry a small, seeded calibration error), heading
from the gyro integrated over the period (the chassis' turn, a bias drawn at each reset and the
period's summed white noise), so it drifts like a real robot's. Rendering is lazy: no GL context is made until
``observe(render=True)`` or ``render_overview`` is first called.
"""

from __future__ import annotations

import math
import os
import time

import numpy as np

from perception.compass import wrap_deg
from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.config.robot import RobotConfig
from tamwg_mj.errors import TrialStopped, UserError
from tamwg_mj.sim import names
from tamwg_mj.sim._mujoco import mujoco
from tamwg_mj.sim.assets import read_default_xml
from tamwg_mj.sim.cameras import (CameraInfo, camera_infos, range_camera_specs,
                                  range_ray_bearings_deg)
from tamwg_mj.sim.front_rays import FrontRays
from tamwg_mj.sim.mjcf_builder import (FOOD_PARKED, ROBOT_GEOM_GROUP, WATER_PARKED,
                                      block_parked, build_xml)
from tamwg_mj.sim.noise_stack import NoiseStack
from tamwg_mj.sim.resources import Resource
from tamwg_mj.sim.observation import MotionObservation, Observation, Pose

EGL_HELP = ("offscreen rendering failed (MUJOCO_GL={gl}: {exc}); install the EGL/Mesa "
            "libraries (apt-get install libegl1 libgl1-mesa-dri) and set MUJOCO_GL=egl before "
            "mujoco is first imported, or run without rendering (tamwg drive --no-images; "
            "tamwg run with a config holding [perception] cameras = false)")


_EMPTY = np.zeros(0)
_EMPTY.setflags(write=False)


class World:
    """Maze + robot physics with noisy odometry, rangefinders and three cameras."""

    def __init__(self, maze: MazeConfig | None = None, robot: RobotConfig | None = None) -> None:
        self.maze = maze or MazeConfig()
        self.robot = robot or RobotConfig()
        default = self.maze == MazeConfig() and self.robot == RobotConfig()
        xml = read_default_xml() if default else build_xml(self.maze, self.robot)
        try:
            self.model = mujoco.MjModel.from_xml_string(xml)
        except ValueError as exc:
            raise UserError(f"the maze and robot of this config do not compile in MuJoCo "
                            f"({str(exc).splitlines()[0]}): check the [robot] and [maze] "
                            "sizes") from None
        self.data = mujoco.MjData(self.model)
        self.cameras: tuple[CameraInfo, ...] = camera_infos(self.robot)
        self._lookup()
        self._renderers: dict[tuple[int, int], mujoco.Renderer] = {}
        self._overview_option = mujoco.MjvOption()
        self._overview_option.flags[mujoco.mjtVisFlag.mjVIS_RANGEFINDER] = 0
        self._eye_option = mujoco.MjvOption()
        self._eye_option.flags[mujoco.mjtVisFlag.mjVIS_RANGEFINDER] = 0
        self._eye_option.geomgroup[ROBOT_GEOM_GROUP] = 0  # the rat does not see its own body
        self.reset(seed=0)

    # --- set-up ----------------------------------------------------------------------------
    def _lookup(self) -> None:
        """Cache every name -> id/address the hot loop needs."""
        m = self.model
        joint = m.joint(names.ROBOT_JOINT)
        self._qadr, self._vadr = int(joint.qposadr[0]), int(joint.dofadr[0])
        self._act = [m.actuator(names.WHEEL_ACTUATORS[s]).id for s in ("left", "right")]
        # Odometry reads the encoder and gyro values straight from the state once per control
        # period (what the jointpos/gyro sensors report; tests/test_world.py checks they agree),
        # so the sensor stage, whose 64 rangefinder rays cost about an mj_step, runs only when
        # the fan is read.
        self._enc = [int(m.joint(names.WHEEL_JOINTS[s]).qposadr[0]) for s in ("left", "right")]
        self._gyro = self._vadr + 5  # free joint: angular velocity in the body frame; z = yaw
        m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_SENSOR
        first = m.sensor("range_0_dist")
        self._range_adr = int(first.adr[0])
        bearings = range_ray_bearings_deg(self.robot)
        self._front = FrontRays(m, [c.name for c in range_camera_specs(self.robot)], bearings)
        self._range_order = np.argsort(bearings, kind="stable")
        self._range_angles = bearings[self._range_order]
        self._range_angles.setflags(write=False)
        self._food = Resource(m, names.FOOD_BODY, names.FOOD_MATERIAL, FOOD_PARKED)
        self._water = Resource(m, names.WATER_BODY, names.WATER_MATERIAL, WATER_PARKED)
        self._blocks = {b: int(m.body_mocapid[m.body(names.block_body(i)).id])
                        for i, b in enumerate(self.maze.layout_blocks)}
        self._dt = float(m.opt.timestep)
        # Views into the state, made once: each attribute read of mjData makes a new one.
        self._qpos, self._qvel, self._ctrl = self.data.qpos, self.data.qvel, self.data.ctrl
        ticks = self.robot.encoder_ticks_per_rev
        self._tick = 2 * math.pi / ticks if ticks else 0.0
        self._substeps = self.robot.substeps
        self._gyro_sigma = math.radians(self.robot.gyro_noise_dps)

    # --- episode control -------------------------------------------------------------------
    def reset(self, seed: int, start_pose: Pose | None = None) -> Observation:
        """Start an episode at ``start_pose`` (default: the maze start), with fresh noise."""
        mujoco.mj_resetData(self.model, self.data)
        self.steps_taken = 0
        self.rng = np.random.default_rng(seed)
        self._noise = NoiseStack(self.rng)
        r = self.robot
        self._gyro_bias = math.radians(r.gyro_bias_dps) * float(self.rng.standard_normal())
        self._odo_radius = r.wheel_radius * (1 + r.wheel_radius_error * self.rng.standard_normal(2))
        self._odo_r = (float(self._odo_radius[0]), float(self._odo_radius[1]))
        self._food.place(self.data, None)
        self._water.place(self.data, None)
        self.place(start_pose or self.maze.start_pose)
        return self.observe()

    def calibrate(self, *, gyro_bias_dps: float | None = None,
                  wheel_radius_errors: tuple[float, float] | None = None) -> None:
        """Set this episode's sensor errors instead of the ones drawn at reset: the gyro's
        constant bias (deg/s) and each wheel's calibration error (fraction, left and right)
        that odometry reads its radius with. For tests and fault studies."""
        if gyro_bias_dps is not None:
            self._gyro_bias = math.radians(float(gyro_bias_dps))
        if wheel_radius_errors is not None:
            self._odo_radius = self.robot.wheel_radius * (1 + np.asarray(wheel_radius_errors,
                                                                           dtype=float))
            self._odo_r = (float(self._odo_radius[0]), float(self._odo_radius[1]))

    def place(self, pose: Pose) -> None:
        """Teleport the robot to ``pose`` at rest; odometry restarts there (benches, tests)."""
        x, y, theta = (float(v) for v in pose)
        half = math.radians(theta) / 2
        q = self.data.qpos
        q[self._qadr:self._qadr + 7] = (x, y, self.robot.axle_height_m,
                                        math.cos(half), 0.0, 0.0, math.sin(half))
        self.data.qvel[self._vadr:self._vadr + 6] = 0.0
        self.data.ctrl[self._act] = 0.0
        mujoco.mj_forward(self.model, self.data)
        self._odom = [x, y, math.radians(theta)]
        self._yaw_end: float | None = None
        self._enc_prev = self._read_encoders()
        self._gyro_last = 0.0

    def set_food(self, xy: tuple[float, float] | None) -> None:
        """Put the food at ``xy`` (or remove it with None)."""
        self._food.place(self.data, xy)
        mujoco.mj_kinematics(self.model, self.data)

    def set_water(self, xy: tuple[float, float] | None) -> None:
        """Put the water at ``xy`` (or remove it with None)."""
        self._water.place(self.data, xy)
        mujoco.mj_kinematics(self.model, self.data)

    def set_blocks(self, blocks: tuple[str, ...] | list[str]) -> None:
        """Set the named blocks across their corridors and park the others."""
        unknown = set(blocks) - set(self._blocks)
        if unknown:
            raise UserError(f"no block named {sorted(unknown)[0]!r} in this maze; its "
                            f"blocks: {', '.join(self._blocks) or 'none'}")
        slabs = self.maze.layout_blocks
        for i, (name, mocap) in enumerate(self._blocks.items()):
            on = name in blocks
            self.data.mocap_pos[mocap] = (slabs[name].x, slabs[name].y, 0.0) if on \
                else block_parked(i)
        mujoco.mj_kinematics(self.model, self.data)

    def eat(self) -> bool:
        """Eat the food if it is within reach: it disappears. True when something was eaten."""
        return self._take(self._food)

    def drink(self) -> bool:
        """Drink the water if it is within reach: it disappears. True when the robot drank."""
        return self._take(self._water)

    def _take(self, item: Resource) -> bool:
        x, y, _ = self.true_pose
        if not item.in_reach(x, y, self.robot.reach_radius):
            return False
        item.take(self.data)
        mujoco.mj_kinematics(self.model, self.data)
        return True

    def set_limits(self, *, max_steps: int | None = None,
                   deadline: float | None = None) -> None:
        """Stop (TrialStopped) once ``max_steps`` physics steps were taken since the last reset,
        or once ``time.perf_counter()`` passes ``deadline``: sim time alone cannot bound a run,
        as MuJoCo restarts its clock when it resets an unstable simulation."""
        self._max_steps, self._deadline = max_steps, deadline

    _max_steps: int | None = None
    _deadline: float | None = None

    def _warnings(self) -> int:
        """MuJoCo's counts of the warnings it resets an unstable simulation on."""
        w = self.data.warning
        return sum(w[int(k)].number for k in (mujoco.mjtWarning.mjWARN_BADQPOS,
                                              mujoco.mjtWarning.mjWARN_BADQVEL,
                                              mujoco.mjtWarning.mjWARN_BADQACC))

    def _check_limits(self) -> None:
        if self._max_steps is not None and self.steps_taken > self._max_steps:
            raise TrialStopped("step_limit", f"{self.steps_taken} physics steps")
        if self._deadline is not None and time.perf_counter() > self._deadline:
            raise TrialStopped("wall_limit", "the trial's wall-clock limit passed")

    # --- stepping --------------------------------------------------------------------------
    def step(self, left_wheel_speed: float, right_wheel_speed: float,
             n_substeps: int | None = None) -> None:
        """Hold the wheel rim speeds (m/s) for ``n_substeps`` physics steps (default: one
        control period)."""
        n = self._substeps if n_substeps is None else int(n_substeps)
        w, radius = self.robot.max_wheel_speed, self.robot.wheel_radius
        ctrl, d = self._ctrl, self.data
        ctrl[self._act[0]] = min(w, max(-w, left_wheel_speed / radius))
        ctrl[self._act[1]] = min(w, max(-w, right_wheel_speed / radius))
        dt = self._dt
        t0 = d.time
        # A reset in the first step of a period that starts at time 0 leaves the clock where
        # it would have been: only then are MuJoCo's warning counters read.
        warned0 = self._warnings() if t0 == 0.0 else None
        # The period's start yaw is the last period's end yaw unless the pose was set since.
        yaw0 = self._yaw_rad() if self._yaw_end is None else self._yaw_end
        mujoco.mj_step(self.model, d, nstep=n)
        # Odometry over the control period: the encoders' advance (quantised) through the
        # calibrated wheel radii, and the gyro integrated over the period: the chassis' turn
        # plus the bias and the sum of n white-noise samples (sigma * sqrt(n) * dt), as the
        # per-step sum was; the pose advances along the period's mid heading.
        q = self._qpos
        left, right = float(q[self._enc[0]]), float(q[self._enc[1]])
        tick = self._tick
        if tick:
            left, right = round(left / tick) * tick, round(right / tick) * tick
        e0, e1 = self._enc_prev
        dl = (left - e0) * self._odo_r[0]
        dr = (right - e1) * self._odo_r[1]
        sigma, bias = self._gyro_sigma, self._gyro_bias
        yaw1 = self._yaw_end = self._yaw_rad()
        turned = math.remainder(yaw1 - yaw0, 2 * math.pi)
        dth = turned + (bias + sigma * self._gyro_noise() / math.sqrt(n)) * n * dt
        rate = float(self._qvel[self._gyro]) + bias + sigma * self._gyro_noise()
        odom = self._odom
        x, y, th = odom
        ds = (dl + dr) / 2
        mid = th + dth / 2
        odom[0] = x + ds * math.cos(mid)
        odom[1] = y + ds * math.sin(mid)
        odom[2] = th + dth
        self._enc_prev = (left, right)
        self._gyro_last = rate
        self.steps_taken += n
        # MuJoCo resets a simulation it finds unstable, and its clock with it: a clock that did
        # not advance by the period is the sign (cheaper than reading its warnings each step).
        if d.time < t0 + (n - 0.5) * dt or not math.isfinite(q[self._qadr]) or \
                (warned0 is not None and self._warnings() > warned0):
            raise TrialStopped("unstable", "MuJoCo found the simulation unstable and reset it "
                               f"at {d.time:.3f} s: check the robot's masses, sizes and "
                               "timestep")
        if self._max_steps is not None or self._deadline is not None:
            self._check_limits()

    def _yaw_rad(self) -> float:
        a = self._qadr + 3
        w, x, y, z = self._qpos[a:a + 4].tolist()
        return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))

    def _gyro_noise(self) -> float:
        """One white-noise sample, N(0, 1) (drawn in batches: sim/noise_stack.py)."""
        return self._noise.pop()

    def correct_heading(self, delta_deg: float) -> None:
        """Shift the odometric heading by ``delta_deg`` (a correction from another sense)."""
        self._odom[2] += math.radians(delta_deg)

    def _read_encoders(self) -> tuple[float, float]:
        q, ticks = self.data.qpos, self.robot.encoder_ticks_per_rev
        left, right = float(q[self._enc[0]]), float(q[self._enc[1]])
        if ticks:
            tick = 2 * math.pi / ticks
            left, right = round(left / tick) * tick, round(right / tick) * tick
        return left, right

    # --- sensing ---------------------------------------------------------------------------
    @property
    def true_pose(self) -> Pose:
        x, y, _, w, qx, qy, qz = self._qpos[self._qadr:self._qadr + 7].tolist()
        return (x, y, math.degrees(math.atan2(2 * (w * qz + qx * qy),
                                              1 - 2 * (qy * qy + qz * qz))))

    @property
    def food_xy(self) -> tuple[float, float] | None:
        return self._food.xy

    @property
    def water_xy(self) -> tuple[float, float] | None:
        return self._water.xy

    def _in_reach(self, pose: Pose | None = None, item: Resource | None = None) -> bool:
        x, y, _ = self.true_pose if pose is None else pose
        return (item or self._food).in_reach(x, y, self.robot.reach_radius)

    def _sense(self) -> None:
        """Run the sensor stage (rangefinders) for the current state."""
        m = self.model
        m.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
        try:
            mujoco.mj_forward(m, self.data)
        finally:
            m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_SENSOR

    def _fan(self) -> tuple[np.ndarray, np.ndarray]:
        """The range fan now (the sensor stage runs for it), sorted by bearing."""
        self._sense()
        n = self.robot.range_rays
        fan = np.array(self.data.sensordata[self._range_adr:self._range_adr + n])
        return fan[self._range_order], self._range_angles

    def observe_motion(self, ranges: bool = False,
                       cone: tuple[float, float] | None = None) -> MotionObservation:
        """The executor's view at the control rate: odometry, gyro, and the fan when
        ``ranges`` (else empty); with ``cone`` = (bearing, half-width) in degrees, only the
        fan's rays within it (cast on their own, far cheaper than the whole fan)."""
        if not ranges:
            fan, angles = _EMPTY, _EMPTY
        elif cone is None:
            fan, angles = self._fan()
        else:
            fan, angles = self._front.cast(self.model, self.data, *cone)
        ox, oy, oth = self._odom
        return MotionObservation(float(self.data.time),
                                 (float(ox), float(oy), wrap_deg(math.degrees(oth))),
                                 math.degrees(self._gyro_last), fan, angles)

    def observe(self, render: bool = False, ranges: bool = True) -> Observation:
        """The robot's senses now; camera images only when ``render``; the rangefinder fan
        (3/4 of the cost of a physics step) only when ``ranges``, else ``ranges`` is empty."""
        fan, angles = self._fan() if ranges else (_EMPTY, _EMPTY)
        ox, oy, oth = (float(v) for v in self._odom)
        pose = self.true_pose
        return Observation(
            sim_time_s=float(self.data.time), cameras=self.cameras, ranges=fan,
            range_angles_deg=angles, odom_pose=(ox, oy, wrap_deg(math.degrees(oth))),
            true_pose=pose, yaw_rate_dps=math.degrees(self._gyro_last),
            wheel_angles_rad=self._enc_prev, food_in_reach=self._in_reach(pose),
            food_eaten=self._food.taken, images=self.render() if render else {},
            water_in_reach=self._in_reach(pose, self._water), water_drunk=self._water.taken)

    # --- rendering -------------------------------------------------------------------------
    def _renderer(self, width: int, height: int) -> mujoco.Renderer:
        key = (width, height)
        if key not in self._renderers:
            try:
                self._renderers[key] = mujoco.Renderer(self.model, height=height, width=width)
            except Exception as exc:  # the GL backends raise assorted types
                detail = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
                raise UserError(EGL_HELP.format(gl=os.environ.get("MUJOCO_GL"), exc=detail)) from None
        return self._renderers[key]

    def _draw(self, camera: str, width: int, height: int, option: mujoco.MjvOption) -> np.ndarray:
        renderer = self._renderer(width, height)
        # Food and water are invisible (alpha 0) so the rangefinders skip them; show them here.
        for item in (self._food, self._water):
            item.show(self.model, True)
        try:
            renderer.update_scene(self.data, camera=camera, scene_option=option)
        finally:
            for item in (self._food, self._water):
                item.show(self.model, False)
        return renderer.render()

    def render(self) -> dict[str, np.ndarray]:
        """The three robot cameras: name -> HxWx3 uint8 RGB (the robot's own body hidden)."""
        return {c.name: self._draw(c.name, c.width, c.height, self._eye_option)
                for c in self.cameras}

    def render_overview(self, width: int = 480, height: int = 480) -> np.ndarray:
        """A top-down view of the whole maze, robot included, for figures and debugging."""
        return self._draw(names.OVERVIEW_CAMERA, width, height, self._overview_option)

    # --- lifetime --------------------------------------------------------------------------
    def close(self) -> None:
        for renderer in self._renderers.values():
            renderer.close()
        self._renderers.clear()

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
