"""Names of the MJCF elements the World looks up (shared by the builder and the World)."""

from __future__ import annotations

FLOOR = "floor"
WALL_PREFIX = "wall_"
ROBOT_BODY = "robot"
ROBOT_JOINT = "robot_root"
IMU_SITE = "imu"
GYRO = "gyro"
FOOD_BODY = "food"
FOOD_GEOM = "food"
FOOD_MATERIAL = "food"
WATER_BODY = "water"
WATER_GEOM = "water"
WATER_MATERIAL = "water"
OVERVIEW_CAMERA = "overview"
WHEEL_JOINTS = {"left": "left_wheel_hinge", "right": "right_wheel_hinge"}
WHEEL_ACTUATORS = {"left": "left_motor", "right": "right_motor"}
ENCODERS = {"left": "left_encoder", "right": "right_encoder"}


def post_geom(colour: str) -> str:
    """The MJCF geom of the post of ``colour`` (colours are unique; a post's name is a free
    label for outputs, so it never has to be a valid, unused MJCF name)."""
    return f"post_{colour}"


def block_body(index: int) -> str:
    """The mocap body of the maze's ``index``-th block (block names are free labels)."""
    return f"block_{index}"
