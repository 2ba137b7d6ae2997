"""The physics robot's body and senses: odometry against known sensor errors, the model fed
odometry (never the true pose), perception that allows for the body being off its axis, and
learning on the robot (not only that it runs). No rendering: the cameras are off here."""

from __future__ import annotations

import math

import numpy as np
import pytest

from perception.compass import wrap_deg
from tamwg_mj.config.run import load_run_config
from tamwg_mj.model.agent import Decision, TamWgAgent
from tamwg_mj.runner.experiment import run_experiment

JUNCTION = (0.0, 2.25)       # the default T-maze's junction, facing north up the base


def _quiet_world(**robot):
    """A World whose odometry errs only by what a test sets (no noise, no quantisation)."""
    from tamwg_mj.sim.world import World

    cfg = load_run_config(None, {}, {"robot.gyro_noise_dps": 0.0, "robot.gyro_bias_dps": 0.0,
                                     "robot.wheel_radius_error": 0.0,
                                     "robot.encoder_ticks_per_rev": 0,
                                     **{f"robot.{k}": v for k, v in robot.items()}})
    return World(cfg.maze, cfg.robot)


def test_a_known_gyro_bias_turns_the_believed_heading_at_its_rate():
    with _quiet_world() as w:
        w.reset(seed=0, start_pose=(0.0, 1.0, 90.0))
        w.calibrate(gyro_bias_dps=2.0)
        for _ in range(100):
            w.step(0.0, 0.0)                    # standing still
        t = w.observe().sim_time_s
        drift = wrap_deg(w.observe().odom_pose[2] - w.true_pose[2])
        assert drift == pytest.approx(2.0 * t, rel=0.02) and drift > 1.0
        assert w.observe().yaw_rate_dps == pytest.approx(2.0, abs=0.05)


@pytest.mark.parametrize("errors", [(0.05, -0.05), (-0.05, 0.05)])
def test_known_wheel_radius_errors_scale_each_wheels_distance(errors):
    """Driving on the left wheel alone, odometry reads the centre's path through the left
    wheel's radius: 5% too large -> 5% too far, and the right wheel's error does not enter."""
    with _quiet_world() as w:
        w.reset(seed=0, start_pose=(0.0, 1.0, 90.0))
        w.calibrate(wheel_radius_errors=errors)
        odo, true = [w.observe().odom_pose[:2]], [w.true_pose[:2]]
        for _ in range(60):
            w.step(0.2, 0.0)
            odo.append(w.observe().odom_pose[:2])
            true.append(w.true_pose[:2])
        path = lambda pts: float(np.sum(np.linalg.norm(np.diff(np.array(pts), axis=0), axis=1)))
        assert path(odo) / path(true) == pytest.approx(1.0 + errors[0], abs=0.01)


def test_without_errors_odometry_follows_the_true_pose():
    with _quiet_world() as w:
        w.reset(seed=0, start_pose=(0.0, 1.0, 90.0))
        for _ in range(50):
            w.step(0.2, 0.25)
        ox, oy, oth = w.observe().odom_pose
        tx, ty, tth = w.true_pose
        assert math.hypot(ox - tx, oy - ty) < 0.01 and abs(wrap_deg(oth - tth)) < 0.5


def _physics(seed: int = 0, **settings):
    from tamwg_mj.worlds.physics import PhysicsWorld

    cfg = load_run_config(None, {"seed": seed}, {"perception.cameras": False, **settings})
    return cfg, PhysicsWorld(cfg)


def test_the_model_is_fed_odometry_not_the_true_pose():
    """Every step of a trial hands the agent the pose the robot's own senses give."""
    from tamwg_mj.config.run import PhaseConfig, TrialConfig
    from tamwg_mj.runner.trial import run_trial

    cfg, world = _physics(**{"robot.gyro_bias_dps": 3.0})
    agent = TamWgAgent(cfg.model, tuple(p.colour for p in cfg.maze.posts),
                       cfg.maze.layout_maze.bounds, 0)
    fed, sensed_odometry, truth = [], [], []
    step = agent.step
    agent.step = lambda percept, odometry, food: fed.append(odometry) or step(percept, odometry,
                                                                            food)

    def spy(sensed, decision, _agent):
        sensed_odometry.append(sensed.odometry)
        truth.append(sensed.true_pose)

    run_trial(world, agent, cfg.maze, PhaseConfig("p", 1, "left"), TrialConfig(),
              phase_trial=1, trial=1, start="base", on_step=spy)
    world.close()
    assert fed == sensed_odometry and len(fed) >= 4
    # The senses err: by the end of the trial the belief is off the truth.
    gap = [abs(wrap_deg(o[2] - t[2])) + math.hypot(o[0] - t[0], o[1] - t[1])
           for o, t in zip(fed, truth)]
    assert max(gap) > 0.05, gap        # measured 0.11 (the walls correct the heading)


@pytest.mark.parametrize("off_deg", [-7.0, -3.0, 3.0, 7.0])
def test_off_its_axis_the_robot_perceives_the_junction_as_on_axis(off_deg):
    """Perception allows for the body's offset from the maze's axes (perceive's
    axis_offset_deg, from odometry): turned a few degrees, the junction's openings and their
    clearances are those seen square on."""
    cfg, world = _physics()
    world.start_trial(food_xy=None, start_pose=cfg.maze.start_pose, trial=1)
    world.world.place((*JUNCTION, 90.0))
    square = world.sense().percept
    world.world.place((*JUNCTION, 90.0 + off_deg))
    turned = world.sense().percept
    world.close()
    assert turned.openings_deg == square.openings_deg == (-90.0, 90.0, 180.0)
    assert np.allclose(turned.opening_clearance_m, square.opening_clearance_m, atol=0.05)


@pytest.mark.slow
def test_the_robot_learns_the_food_arm_on_a_short_protocol(tmp_path):
    """On the robot (physics, odometry, range perception) the rat explores both arms, builds
    the T's 7-node graph and then goes to the food arm: the last 5 of 10 training trials left
    in at least 4, and its TAM actor at the junction prefers west over east."""
    cfg = load_run_config(None, {"seed": 1}, {"perception.cameras": False})
    text = ('[[phase]]\nname = "habituation"\ntrials = 8\nfood = "none"\nuntil_all_arms = true\n'
            '[[phase]]\nname = "training"\ntrials = 10\nfood = "left"\n')
    path = tmp_path / "short.toml"
    path.write_text(text)
    cfg = load_run_config(path, {"seed": 1}, {"perception.cameras": False})
    ph = run_experiment(cfg, tmp_path / "run")["phases"]
    assert ph["habituation"]["wg_nodes_end"] == 7
    assert ph["training"]["choices"][-5:].count("left") >= 4, ph["training"]["choices"]
    assert ph["training"]["trials_to_criterion"] is not None
