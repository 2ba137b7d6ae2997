"""Sensor faults: injected by config, never an exception in the loop, flagged by perception."""

import dataclasses

import numpy as np
import pytest

from tamwg_mj.config.run import FaultConfig, PhaseConfig, load_run_config
from tamwg_mj.runner.experiment import run_experiment
from tamwg_mj.worlds.faults import OdometrySlip, faulty_images, faulty_ranges


def test_no_faults_draw_nothing_and_change_nothing():
    rng = np.random.default_rng(0)
    state = rng.bit_generator.state
    r = np.array([1.0, -1.0, 2.0])
    imgs = {"cam_front": np.full((4, 4, 3), 100, np.uint8)}
    assert np.array_equal(faulty_ranges(r, FaultConfig(), rng), r)
    assert faulty_images(imgs, FaultConfig(), rng) is imgs
    assert OdometrySlip(0.0)((1.0, 2.0, 3.0), rng) == (1.0, 2.0, 3.0)
    assert rng.bit_generator.state == state


def test_range_faults():
    rng = np.random.default_rng(1)
    r = np.full(1000, 2.0)
    noisy = faulty_ranges(r, FaultConfig(range_noise_sigma=0.05), rng)
    assert 0.03 < noisy.std() < 0.07
    dropped = faulty_ranges(r, FaultConfig(range_dropout_prob=0.3), rng)
    assert 0.25 < np.mean(dropped == -1.0) < 0.35


def test_camera_faults():
    rng = np.random.default_rng(2)
    imgs = {f"c{i}": np.full((8, 8, 3), 120, np.uint8) for i in range(200)}
    black = faulty_images(imgs, FaultConfig(black_frame_prob=0.5), rng)
    n_black = sum(not v.any() for v in black.values())
    assert 70 < n_black < 130
    noisy = faulty_images(imgs, FaultConfig(camera_noise_sigma=10.0), rng)
    assert 5 < np.std(noisy["c0"].astype(float)) < 15


def test_wheel_slip_drifts_odometry():
    rng = np.random.default_rng(3)
    slip = OdometrySlip(0.05)
    out = [slip((0.1 * k, 0.0, 0.0), rng) for k in range(50)]
    assert out[0] == (0.0, 0.0, 0.0)
    assert abs(out[-1][1]) > 1e-4                 # drifted sideways


def test_fault_config_validation():
    with pytest.raises(Exception, match="probability"):
        FaultConfig(black_frame_prob=1.5)
    with pytest.raises(Exception, match=r"must be in \[0, 10\] m"):
        FaultConfig(range_noise_sigma=-1.0)


@pytest.mark.render
def test_physics_loop_survives_heavy_faults(tmp_path):
    cfg = load_run_config(None, {"world": "physics", "seed": 3})
    cfg = dataclasses.replace(
        cfg, phase=(PhaseConfig("habituation", 2, "none"), PhaseConfig("training", 2, "left")),
        faults=FaultConfig(range_noise_sigma=0.05, range_dropout_prob=0.2,
                           camera_noise_sigma=20.0, black_frame_prob=0.3, wheel_slip=0.05))
    flags: set[str] = set()
    summary = run_experiment(cfg, tmp_path, on_step=lambda s, d, a: flags.update(
        f.split(":")[0] for f in s.percept.flags))
    assert summary["totals"]["trials"] >= 3
    assert "black_frame" in flags


SLIP = 0.15     # twice the high level's, so that the drift shows within a short run


def _heading_errors(tmp_path, heading_from_walls: bool) -> list[float]:
    """|believed - true heading| at every decision of a short run at the high fault level."""
    cfg = load_run_config(None, {"world": "physics", "seed": 3})
    cfg = dataclasses.replace(
        cfg, phase=(PhaseConfig("habituation", 4, "none"),),
        robot=dataclasses.replace(cfg.robot, heading_from_walls=heading_from_walls),
        faults=FaultConfig(range_noise_sigma=0.05, range_dropout_prob=0.15, wheel_slip=SLIP))
    errs: list[float] = []
    run_experiment(cfg, tmp_path / str(heading_from_walls), on_step=lambda s, d, a: errs.append(
        abs((s.odometry[2] - s.true_pose[2] + 180.0) % 360.0 - 180.0)))
    return errs


@pytest.mark.render
def test_the_walls_correct_the_slipping_heading_through_noisy_ranges(tmp_path):
    """Wheel slip turns every turn into a heading error (27 degrees sigma over 180 degrees at
    slip 0.15); the walls, fitted through 5 cm range noise and 15% dropouts, keep the believed
    heading within a few degrees (perception/wall_compass.py); without the compass the error
    grows turn by turn (the slip restarts at every trial)."""
    with_walls = np.array(_heading_errors(tmp_path, True))
    without = np.array(_heading_errors(tmp_path, False))
    # measured: with the walls mean 0.8, 90th percentile 1.6; without mean 7.5, 90th 15
    assert with_walls.mean() < 1.5 and np.percentile(with_walls, 90) < 3.0, with_walls
    assert without.mean() > 3 * with_walls.mean(), (without.mean(), with_walls.mean())
