"""The motion executor with its turn and move loops compiled, for the MuJoCo World.

``MotionExecutor`` (controllers/executor.py) over ``World.step`` is the reference and stays
the executor of every other world. This one runs the same loops in ``sim/drive_loops.py``:
it hands them the World's odometry state and enough gyro noise for the longest motion the
timeouts allow, takes the state back, and reports what the reference reports (the same
MotionResult, the same TrialStopped). The run config's ``control_backend`` picks it.
"""

from __future__ import annotations

import math
import time
from typing import Callable

import numpy as np

from controllers.config import ControllerConfig
from controllers.executor import MotionExecutor, MotionResult
from tamwg_mj.errors import TrialStopped
from tamwg_mj.sim import drive_loops as L
from tamwg_mj.sim._mujoco import mujoco
from tamwg_mj.sim.mj_calls import addresses, clock_address
from tamwg_mj.sim.world import World

# The controller config as drive_loops' cp array (its C_* indices, in this order).
_CONTROLLER_KEYS = (
    "turn_kp", "turn_kd", "hold_kp", "hold_kd", "max_turn_rate_dps", "heading_tol_deg",
    "rate_tol_dps", "settle_s", "cruise_speed", "min_speed", "accel", "distance_kp",
    "distance_tol", "stop_distance_m", "range_check_steps", "front_cone_deg", "stall_window_s",
    "stall_min_progress_m", "stall_min_turn_deg", "turn_timeout_s", "move_timeout_factor",
    "move_timeout_margin_s")
_STATUS = {L.DONE: "done", L.TIMEOUT: "timeout", L.BLOCKED: "blocked", L.WALL: "blocked",
           L.STALLED: "blocked"}


class CompiledExecutor(MotionExecutor):
    """``MotionExecutor`` for a ``World``, its loops compiled; ``on_path`` receives the true
    pose rows (sim time, x, y, yaw deg) of every control period, as the reference's
    ``on_control`` would have recorded them."""

    def __init__(self, world: World, config: ControllerConfig | None = None, *,
                 wheel_base_m: float = 0.18,
                 on_path: Callable[[np.ndarray], None] | None = None) -> None:
        super().__init__(world, config, wheel_base_m=wheel_base_m)
        self.on_path = on_path
        m, d = world.model, world.data
        step, kin, camlight, ray = addresses()
        self._fn = np.array([step, kin, camlight, ray, m._address, d._address,
                             clock_address()], dtype=np.int64)
        warn = mujoco.mjtWarning
        self._ip = np.array([world._qadr, world._enc[0], world._enc[1], world._gyro,
                             world._act[0], world._act[1], world._substeps,
                             world._front._body, int(warn.mjWARN_BADQPOS),
                             int(warn.mjWARN_BADQVEL), int(warn.mjWARN_BADQACC),
                             time.CLOCK_MONOTONIC],
                            dtype=np.int64)
        self._clock = np.zeros(1)    # mjData.time, kept by the loops step by step
        self._warn = d.warning.number
        self._xpos, self._xmat = d.cam_xpos, d.cam_xmat
        self._period_s = world._substeps * world._dt
        self._rays: dict[tuple[float, float], tuple[np.ndarray, ...]] = {}
        self._cp_of: ControllerConfig | None = None
        self._cp_array = np.zeros(0)

    # --- the World's state, in and out ------------------------------------------------------
    def _cp(self) -> np.ndarray:
        """The controller config as the loops' array, remade when the config is replaced."""
        if self._cp_of is not self.config:
            self._cp_array = np.array([getattr(self.config, k) for k in _CONTROLLER_KEYS],
                                      dtype=float)
            self._cp_of = self.config
        return self._cp_array

    def _wp(self) -> np.ndarray:
        w, r = self.world, self.world.robot
        return np.array([w._dt, r.max_wheel_speed, r.wheel_radius, w._tick, w._odo_r[0],
                         w._odo_r[1], w._gyro_bias, w._gyro_sigma, self.wheel_base])

    def _io(self, periods: int) -> tuple[np.ndarray, np.ndarray]:
        """The odometry state, and noise for ``periods`` control periods (two draws each),
        drawn in World's batches so the stream is the one World.step would pop."""
        w = self.world
        noise = w._noise.reserve(2 * periods + 2)
        yaw_end = math.nan if w._yaw_end is None else w._yaw_end
        max_steps = -1 if w._max_steps is None else w._max_steps
        # The deadline on perf_counter's scale, moved onto the monotonic clock's.
        deadline = math.inf if w._deadline is None else \
            w._deadline - time.perf_counter() + time.clock_gettime(time.CLOCK_MONOTONIC)
        io = np.array([*w._odom, *w._enc_prev, yaw_end, w._gyro_last, w.steps_taken,
                       max_steps, w._noise.size, deadline], dtype=float)
        self._clock[0] = w.data.time
        return io, noise

    def _give_back(self, io: np.ndarray, path: np.ndarray, npath: int) -> None:
        w = self.world
        w._odom = [float(io[L.O_X]), float(io[L.O_Y]), float(io[L.O_TH])]
        w._enc_prev = (float(io[L.O_ENC_L]), float(io[L.O_ENC_R]))
        w._yaw_end = None if math.isnan(io[L.O_YAW_END]) else float(io[L.O_YAW_END])
        w._gyro_last = float(io[L.O_GYRO])
        w.steps_taken = int(io[L.O_STEPS])
        w._noise.size = int(io[L.O_NOISE])
        if npath and self.on_path is not None:
            self.on_path(path[:npath])

    def _stopped(self, code: int) -> None:
        """Raise what World.step raises."""
        w = self.world
        if code != L.UNSTABLE and w.data.time != self._clock[0]:
            raise RuntimeError(f"compiled drive loop: its clock {self._clock[0]!r} s is not "
                               f"MuJoCo's {w.data.time!r} s")
        if code == L.UNSTABLE:
            raise TrialStopped("unstable", "MuJoCo found the simulation unstable and reset it "
                               f"at {w.data.time:.3f} s: check the robot's masses, sizes and "
                               "timestep")
        if code == L.STEP_LIMIT:
            raise TrialStopped("step_limit", f"{w.steps_taken} physics steps")
        if code == L.FULL:
            raise RuntimeError("compiled drive loop: a buffer was sized too small")
        if code == L.WALL_LIMIT:
            raise TrialStopped("wall_limit", "the trial's wall-clock limit passed")

    def _periods(self, limit_s: float) -> int:
        """Control periods a motion of at most ``limit_s`` sim seconds can take."""
        return int(limit_s / self._period_s) + 8

    # --- the loops --------------------------------------------------------------------------
    def _run(self, loop, limit_s: float, *args) -> tuple:
        """Run ``loop`` (a drive_loops loop) for a motion of at most ``limit_s`` sim seconds
        with the World's state, give the state back and raise what the reference raises."""
        periods = self._periods(limit_s)
        io, noise = self._io(periods)
        path = np.empty((periods, 4))
        w = self.world
        out = loop(self._fn, self._ip, self._wp(), self._cp(), io, w._qpos, w._qvel, w._ctrl,
                   self._clock, self._warn, noise, path, *args)
        self._give_back(io, path, out[1])
        self._stopped(out[0])
        return out

    def turn(self, heading_deg: float) -> MotionResult:
        c = self.config
        code, _, error, elapsed = self._run(L.turn_loop, c.turn_timeout_s, float(heading_deg))
        reason = ""
        if code == L.TIMEOUT:
            reason = f"heading error {error:.1f} deg after {c.turn_timeout_s} s"
        elif code == L.BLOCKED:
            reason = f"turned < {c.stall_min_turn_deg} deg in {c.stall_window_s} s"
        return MotionResult(_STATUS[code], 0.0, error, 0.0, elapsed, reason)

    def _cone(self, bearing: float) -> tuple[np.ndarray, ...]:
        """The cone's rays and their buffers, per bearing and cone width (a config may be
        replaced between motions)."""
        key = (bearing, float(self.config.front_cone_deg))
        if key not in self._rays:
            cams, starts, local, bearings = self.world._front.packed(*key)
            n = bearings.size
            self._rays[key] = (cams, starts, local, bearings, np.empty(3 * n), np.empty(n),
                               np.empty(n, dtype=np.int32))
        return self._rays[key]

    def move(self, displacement_m: float, heading_deg: float) -> MotionResult:
        c = self.config
        limit = c.move_timeout_factor * abs(displacement_m) / c.cruise_speed + \
            c.move_timeout_margin_s
        rays = self._cone(0.0 if displacement_m >= 0 else 180.0)
        code, _, dist, error, max_err, elapsed, to_go, limit = self._run(
            L.move_loop, limit, *rays, self._xpos, self._xmat, float(displacement_m),
            float(heading_deg))
        reason = ""
        if code == L.WALL:
            reason = f"wall closer than {c.stop_distance_m} m ahead"
        elif code == L.TIMEOUT:
            reason = f"{to_go:.3f} m to go after {limit:.1f} s"
        elif code == L.STALLED:
            reason = (f"moved < {c.stall_min_progress_m} m in {c.stall_window_s} s "
                      "(stalled)")
        return MotionResult(_STATUS[code], dist, error, max_err, elapsed, reason)


def warm_up() -> None:
    """Load the loops' compiled code (numba's cache, or compile it) now: a short turn and
    move of a default World."""
    with World() as world:
        ex = CompiledExecutor(world, wheel_base_m=world.robot.wheel_base)
        ex.execute(world.maze.start_pose[2], 0.01)
