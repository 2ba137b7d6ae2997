"""The MuJoCo World: rangefinders, odometry, food, placement (rendering-free unless marked)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from perception.compass import wrap_deg
from tamwg_mj.geometry import maze_segments
from tamwg_mj.maze.rays import ray_distances
from tamwg_mj.sim import names
from perception.camera import RIG_HFOV_DEG as CAMERA_HFOV_DEG
from perception.camera import u_to_bearing_deg as bearing_deg
from tamwg_mj.sim.cameras import camera_infos, fovy_deg
from tamwg_mj.config.robot import RobotConfig

POSES = [(0.0, 0.25, 90.0), (0.1, 1.0, 30.0), (0.0, 2.25, -135.0), (-1.2, 2.3, 180.0),
         (1.5, 2.2, 12.5), (-0.05, 0.6, 263.0)]


@pytest.mark.parametrize("pose", POSES)
def test_ranges_match_exact_geometry(world, pose):
    world.reset(seed=1, start_pose=pose)
    obs = world.observe()
    x, y, th = obs.true_pose
    ref = ray_distances(maze_segments(world.maze), x, y, np.radians(obs.range_angles_deg + th))
    assert obs.ranges.shape == (world.robot.range_rays,)
    assert np.all(obs.ranges > 0)
    assert np.max(np.abs(obs.ranges - ref)) < 0.02


def test_range_angles_sorted_and_wrapped(world):
    a = world.observe().range_angles_deg
    assert np.all(np.diff(a) > 0) and a[0] >= -180 and a[-1] < 180
    gaps = np.diff(np.concatenate([a, [a[0] + 360]]))
    assert gaps.max() < 2.5 * 360 / len(a)   # the fan covers the whole circle


def test_food_is_invisible_to_rangefinders_and_not_an_obstacle(world):
    world.reset(seed=0, start_pose=(-1.0, 2.25, 180.0))
    before = world.observe().ranges
    world.set_food(world.maze.food_xy("left"))
    assert np.allclose(world.observe().ranges, before)
    world.place((-1.2, 2.25, 180.0))
    for _ in range(100):
        world.step(0.2, 0.2)
    assert world.true_pose[0] < -1.55          # drove over the food's place
    assert world.observe().food_in_reach


def test_eat(world):
    world.reset(seed=0)
    world.set_food(world.maze.food_xy("right"))
    assert not world.observe().food_in_reach and not world.eat()
    world.place((*world.maze.food_xy("right"), 0.0))
    assert world.observe().food_in_reach
    assert world.eat() and world.observe().food_eaten
    assert not world.eat() and world.food_xy is None


def test_odometry_reads_the_encoder_and_gyro_sensors(world):
    import mujoco
    world.reset(seed=0)
    for _ in range(20):
        world.step(0.1, 0.25)
    world.observe()  # runs the sensor stage
    sd, m = world.data.sensordata, world.model
    enc = [sd[m.sensor(names.ENCODERS[s]).adr[0]] for s in ("left", "right")]
    q = [world.data.qpos[m.joint(names.WHEEL_JOINTS[s]).qposadr[0]] for s in ("left", "right")]
    assert np.allclose(enc, q)
    gyro_z = sd[m.sensor(names.GYRO).adr[0] + 2]
    assert gyro_z == pytest.approx(world.data.qvel[5], abs=1e-9)
    assert mujoco.mjtDisableBit.mjDSBL_SENSOR & m.opt.disableflags


def test_odometry_starts_at_reset_pose_and_stays_close(world):
    """Each error source's own effect is pinned in test_body_senses.py."""
    world.reset(seed=3, start_pose=(0.0, 0.3, 90.0))
    assert world.observe().odom_pose == pytest.approx((0.0, 0.3, 90.0))
    for _ in range(250):
        world.step(0.3, 0.3)
    obs = world.observe()
    err = math.hypot(obs.odom_pose[0] - obs.true_pose[0], obs.odom_pose[1] - obs.true_pose[1])
    assert err < 0.05 * (obs.true_pose[1] - 0.3)


def test_noise_is_seeded(world):
    def run(seed):
        world.reset(seed=seed)
        for _ in range(50):
            world.step(0.2, -0.2)
        return world.observe().odom_pose
    assert run(5) == run(5)
    assert run(5) != run(6)


def test_turns_in_place_inside_the_corridor(world):
    world.reset(seed=0, start_pose=(0.0, 1.0, 90.0))
    for _ in range(150):                        # ~1.5 turns at ~3.3 rad/s
        world.step(-0.3, 0.3)
    x, y, _ = world.true_pose
    assert math.hypot(x, y - 1.0) < 0.02
    walls = {world.model.geom(f"{names.WALL_PREFIX}{i}").id for i in range(8)}
    touching = {c.geom1 for c in world.data.contact[:world.data.ncon]} | \
        {c.geom2 for c in world.data.contact[:world.data.ncon]}
    assert not walls & touching


def test_step_clips_wheel_speeds(world):
    world.reset(seed=0)
    world.step(100.0, -100.0)
    assert abs(world.data.ctrl[0]) == pytest.approx(world.robot.max_wheel_speed)


def test_camera_info_matches_model(world):
    for cam in world.cameras:
        mcam = world.model.camera(cam.name)
        assert mcam.fovy[0] == pytest.approx(fovy_deg(cam), abs=1e-4)
        assert world.model.cam_resolution[mcam.id].tolist() == [cam.width, cam.height]
        assert bearing_deg(cam, cam.cx) == pytest.approx(cam.yaw_deg)
        assert bearing_deg(cam, 0.0) == pytest.approx(cam.yaw_deg + CAMERA_HFOV_DEG / 2)
        assert bearing_deg(cam, cam.width) == pytest.approx(cam.yaw_deg - CAMERA_HFOV_DEG / 2)
        pos = world.data.cam_xpos[mcam.id]
        assert pos[2] == pytest.approx(cam.height_m, abs=2e-3)
    yaws = sorted(c.yaw_deg for c in camera_infos(RobotConfig()))
    assert yaws == pytest.approx([-106.667, 0.0, 106.667], abs=1e-3)


def _post_bearing(maze, colour, pose):
    post = next(p for p in maze.posts if p.colour == colour)
    return wrap_deg(math.degrees(math.atan2(post.y - pose[1], post.x - pose[0])) - pose[2])


HUES = {"red": (255, 0, 0), "blue": (0, 0, 255), "yellow": (255, 255, 0), "green": (0, 255, 0)}


def _colour_columns(images, cameras, rgb):
    """Bearings of image columns that contain pixels of (nearly) this pure colour."""
    found = []
    for cam in cameras:
        img = images[cam.name].astype(int)
        mask = np.all(np.abs(img - np.array(rgb)) < 40, axis=2)
        found += [float(bearing_deg(cam, j + 0.5)) for j in np.nonzero(mask.any(axis=0))[0]]
    return found


@pytest.mark.render
def test_each_post_visible_from_start_at_its_bearing(world):
    world.reset(seed=0)
    obs = world.observe(render=True)
    assert set(obs.images) == {"cam_front", "cam_left", "cam_right"}
    for img in obs.images.values():
        assert img.shape == (120, 160, 3) and img.dtype == np.uint8
    for colour, expected in (("yellow", -82.0), ("red", 31.0), ("blue", -31.0)):
        assert _post_bearing(world.maze, colour, obs.true_pose) == pytest.approx(expected, abs=1.5)
        cols = _colour_columns(obs.images, obs.cameras, HUES[colour])
        assert cols, f"{colour} post not seen"
        assert abs(np.median(cols) - expected) < 1.0


@pytest.mark.render
def test_food_rendered_only_when_present_and_robot_hidden(world):
    world.reset(seed=0, start_pose=(0.0, 2.25, 180.0))
    assert not _colour_columns(world.render(), world.cameras, HUES["green"])
    world.set_food(world.maze.food_xy("left"))
    cols = _colour_columns(world.render(), world.cameras, HUES["green"])
    assert cols and abs(np.median(cols)) < 3.0
    assert world.model.mat_rgba[world.model.material("food").id, 3] == 0.0  # rays still skip it
    # The robot's own body is not in its views: the lowest rows show floor grey, not robot grey.
    bottom = world.render()["cam_front"][-1]
    assert np.all(np.abs(bottom.astype(int) - bottom[0].astype(int)) < 20)
