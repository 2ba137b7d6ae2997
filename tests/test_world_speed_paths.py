"""The physics loop's fast paths: odometry per control period, instability seen from the
clock at any time, the motion observation, and the run floor that tamwg bench divides by."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from tamwg_mj.config.robot import RobotConfig
from tamwg_mj.errors import TrialStopped
from tamwg_mj.sim.world import World


def _drive(world: World, periods: int, left: float, right: float) -> None:
    for _ in range(periods):
        world.step(left, right)


def test_noiseless_odometry_follows_the_true_pose_per_control_period():
    robot = dataclasses.replace(RobotConfig(), gyro_noise_dps=0.0, gyro_bias_dps=0.0,
                                wheel_radius_error=0.0)
    with World(robot=robot) as world:
        world.reset(seed=3)
        _drive(world, 60, 0.2, 0.2)               # straight up the base
        _drive(world, 40, -0.05, 0.05)            # turning in place
        _drive(world, 30, 0.15, 0.2)              # an arc
        x, y, th = world.observe_motion().odom_pose
        tx, ty, tth = world.true_pose
        assert math.hypot(x - tx, y - ty) < 0.01  # wheel slip and encoder ticks only
        assert abs((th - tth + 180) % 360 - 180) < 0.05   # the gyro integrates the turn


def test_gyro_noise_sums_like_per_step_samples():
    """Per period the heading noise is sigma * sqrt(n) * dt (n samples summed)."""
    robot = dataclasses.replace(RobotConfig(), gyro_bias_dps=0.0, wheel_radius_error=0.0)
    with World(robot=robot) as world:
        drifts = []
        for seed in range(40):
            world.reset(seed=seed)
            _drive(world, 50, 0.0, 0.0)           # standing still: the heading only drifts
            drifts.append(world.observe_motion().odom_pose[2] - world.true_pose[2])
        n, dt = robot.substeps, robot.timestep
        expected = robot.gyro_noise_dps * math.sqrt(n * 50) * dt      # deg after 50 periods
        assert np.std(drifts) == pytest.approx(expected, rel=0.35)


@pytest.mark.parametrize("periods", [0, 7])
def test_an_unstable_simulation_is_caught_at_any_time(world, periods):
    world.reset(seed=0)
    world.set_limits()
    _drive(world, periods, 0.1, 0.1)
    world.data.qvel[:] = 1e30
    with pytest.raises(TrialStopped) as exc:
        world.step(0.1, 0.1)
    assert exc.value.outcome == "unstable"
    world.reset(seed=0)


def test_motion_observation_reads_the_fan_only_when_asked(world):
    world.reset(seed=0)
    quiet, full = world.observe_motion(False), world.observe_motion(True)
    assert len(quiet.ranges) == 0 and quiet.range_toward() == math.inf
    assert len(full.ranges) == world.robot.range_rays
    assert full.odom_pose == world.observe(ranges=False).odom_pose
    assert 0 < full.range_toward(0.0) < 10


@pytest.mark.render
def test_a_floor_slice_times_bare_physics_and_renders():
    from tamwg_mj.config.maze import MazeConfig
    from tamwg_mj.sim.floor import FloorMeter

    with FloorMeter(MazeConfig(), RobotConfig()) as meter:
        physics, render = meter.measure(2.0, 3)
        assert meter.steps == round(2.0 / RobotConfig().timestep) and meter.render_sets == 3
        assert physics > 0 and render > 0
        assert (meter.physics_s, meter.render_s) == (physics, render)


def test_floor_slices_add_up_to_the_whole_runs_steps_and_time_nothing_empty():
    from tamwg_mj.config.maze import MazeConfig
    from tamwg_mj.sim.floor import FloorMeter

    dt = RobotConfig().timestep
    with FloorMeter(MazeConfig(), RobotConfig(), render=False) as meter:
        assert meter.measure(0.0, 0) == (0.0, 0.0)          # an empty slice takes no time
        for _ in range(3):
            physics, render = meter.measure(1.5 * dt, 4)     # 1.5 steps each: 2, 1, 2
            assert render == 0.0                            # no cameras: no renders
        assert meter.steps == round(4.5) and meter.render_sets == 0
        assert meter.render_s == 0.0 and meter.physics_s > 0
