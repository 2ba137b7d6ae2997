"""Generate the maze + robot MJCF from (MazeConfig, RobotConfig) with dm_control's ``mjcf``.

The XML text is a pure function of the two configs (the committed default asset
``assets/mjcf/tmaze.xml`` is its output for the defaults; tests/test_assets.py checks that).
Look: walls and floor flat neutral greys, posts and food emissive in their colours, one
shadowless light plus an ambient headlight, no skybox, no multisampling (llvmpipe renders
this in ~1-2 ms a frame at 160x120).
"""

from __future__ import annotations

import numpy as np

from tamwg_mj.sim._mujoco import mujoco  # noqa: F401  (before dm_control, which imports it)
from dm_control import mjcf  # noqa: E402

from perception.colour import COLOURS, FOOD_COLOUR, WATER_COLOUR  # noqa: E402
from tamwg_mj.config.maze import MazeConfig  # noqa: E402
from tamwg_mj.config.robot import RobotConfig  # noqa: E402
from tamwg_mj.sim import names  # noqa: E402
from tamwg_mj.sim.cameras import camera_infos, fovy_deg, range_camera_specs  # noqa: E402

FLOOR_GREY = 0.35
WALL_GREY = 0.6
ROBOT_GREY = 0.25
# Robot geoms live in this group, which the World hides from its own cameras.
ROBOT_GEOM_GROUP = 2
# Where the food waits while absent: far outside the maze, out of every camera's view.
FOOD_PARKED = (0.0, 0.0, -5.0)
# Everything absent waits at the food's spot: a body parked further away would grow MuJoCo's
# model extent, which scales the cameras' near clipping plane (the floor just ahead of the
# robot then rendered black).
WATER_PARKED = FOOD_PARKED


def block_parked(index: int) -> tuple[float, float, float]:
    """Where block ``index`` waits while it is not set: below the floor, out of every view
    (with the food: see WATER_PARKED)."""
    return FOOD_PARKED


def _r(values, nd: int = 6) -> list[float]:
    """Rounded floats, so the XML text does not carry float noise."""
    return [round(float(v), nd) + 0.0 for v in np.atleast_1d(values)]


def _xyaxes(yaw_deg: float) -> list[float]:
    """Camera axes looking horizontally along ``yaw_deg`` (MuJoCo cameras look along -z)."""
    c, s = np.cos(np.radians(yaw_deg)), np.sin(np.radians(yaw_deg))
    return _r([s, -c, 0.0, 0.0, 0.0, 1.0])  # x = right of the view, y = up


# The lit colour of an emissive material is rgb x (1 + the lights), clipped at 1. A primary
# (channels 0 or 1) keeps its hue when clipped; a mixed colour (orange, azure, ...) would not,
# so its rgb is scaled below the clip of the brightest lighting: ambient + diffuse + top light.
MAX_LIGHT = 0.55 + 0.25 + 0.35


def render_rgb(colour: str) -> tuple[float, float, float]:
    """The material rgb that renders palette colour ``colour`` with its own hue."""
    rgb = COLOURS[colour]
    if all(c in (0.0, 1.0) for c in rgb):
        return rgb
    return tuple(c / (1.0 + MAX_LIGHT) for c in rgb)  # type: ignore[return-value]


def _neighbours(segs: np.ndarray) -> tuple[list[int], list[int]]:
    """For each wall face, the face ending where it starts and the one starting where it ends."""
    starts = {(round(s[0], 9), round(s[1], 9)): i for i, s in enumerate(segs)}
    ends = {(round(s[2], 9), round(s[3], 9)): i for i, s in enumerate(segs)}
    prev = [ends.get((round(s[0], 9), round(s[1], 9)), i) for i, s in enumerate(segs)]
    nxt = [starts.get((round(s[2], 9), round(s[3], 9)), i) for i, s in enumerate(segs)]
    return prev, nxt


def wall_boxes(maze: MazeConfig) -> list[tuple[list[float], list[float], list[float] | None]]:
    """(centre, half-sizes, quaternion or None) of one box per inner wall face, each box just
    outside its face.

    Boxes are extended by the wall thickness at convex corners (closing the corner) and not
    at reflex ones, where an extension would stick into the neighbouring corridor. Faces run
    with the free space on their left; axis-aligned boxes carry no rotation.
    """
    segs = maze.layout_maze.walls
    t, hz = maze.wall_thickness, maze.wall_height / 2
    dirs = [np.array([s[2] - s[0], s[3] - s[1]]) / np.hypot(s[2] - s[0], s[3] - s[1]) for s in segs]
    prev, nxt = _neighbours(segs)

    def convex(a: np.ndarray, b: np.ndarray) -> bool:   # a left turn: the corner is convex
        return float(a[0] * b[1] - a[1] * b[0]) > 1e-9

    boxes = []
    for i, s in enumerate(segs):
        u = dirs[i]
        normal = np.array([u[1], -u[0]])  # outward: right of the face
        ext0 = t if prev[i] != i and convex(dirs[prev[i]], u) else 0.0
        ext1 = t if nxt[i] != i and convex(u, dirs[nxt[i]]) else 0.0
        length = float(np.hypot(s[2] - s[0], s[3] - s[1]))
        mid = (s[:2] + s[2:]) / 2 + u * (ext1 - ext0) / 2 + normal * t / 2
        along = (length + ext0 + ext1) / 2
        quat = None
        if abs(u[0]) > 1 - 1e-9:
            half = [along, t / 2]
        elif abs(u[1]) > 1 - 1e-9:
            half = [t / 2, along]
        else:
            yaw = np.arctan2(u[1], u[0]) / 2
            half, quat = [along, t / 2], _r([np.cos(yaw), 0.0, 0.0, np.sin(yaw)])
        boxes.append((_r([mid[0], mid[1], hz]), _r([*half, hz]), quat))
    return boxes


def _add_world(root: mjcf.RootElement, maze: MazeConfig) -> None:
    asset, world = root.asset, root.worldbody
    asset.add("material", name="floor", rgba=_r([FLOOR_GREY] * 3 + [1]), reflectance=0,
              specular=0, shininess=0)
    asset.add("material", name="wall", rgba=_r([WALL_GREY] * 3 + [1]), specular=0, shininess=0)
    segs = maze.layout_maze.walls
    xs = [abs(s[0]) for s in segs] + [abs(p.x) for p in maze.posts]
    ys = [abs(s[1]) for s in segs] + [abs(p.y) for p in maze.posts]
    extent = _r([max(xs) + 1.0, max(ys) + 1.0, 0.1], 3)
    world.add("geom", name=names.FLOOR, type="plane", size=extent, material="floor")
    world.add("light", name="top", directional=True, castshadow=False, pos=[0, 0, 5],
              dir=[0, 0, -1], diffuse=[0.35] * 3, specular=[0, 0, 0])
    for i, (pos, size, quat) in enumerate(wall_boxes(maze)):
        extra = {} if quat is None else {"quat": quat}
        world.add("geom", name=f"{names.WALL_PREFIX}{i}", type="box", pos=pos, size=size,
                  material="wall", **extra)
    for post in maze.posts:
        asset.add("material", name=f"post_{post.colour}", rgba=_r([*render_rgb(post.colour), 1]),
                  emission=1, specular=0, shininess=0)
        world.add("geom", name=names.post_geom(post.colour), type="cylinder", material=f"post_{post.colour}",
                  pos=_r([post.x, post.y, post.height / 2]), size=_r([post.radius, post.height / 2]))
    # Food: a mocap body moved at run time. Not a collider (contype/conaffinity 0); its
    # material alpha is 0 so rangefinders skip it (they ignore invisible geoms) and the World
    # sets the alpha to 1 only while it renders.
    # Water (the thirst drive's resource) likewise, in its own colour and the food's size.
    for body, geom, mat, colour, parked in (
            (names.FOOD_BODY, names.FOOD_GEOM, names.FOOD_MATERIAL, FOOD_COLOUR, FOOD_PARKED),
            (names.WATER_BODY, names.WATER_GEOM, names.WATER_MATERIAL, WATER_COLOUR,
             WATER_PARKED)):
        asset.add("material", name=mat, rgba=_r([*COLOURS[colour], 0]),
                  emission=1, specular=0, shininess=0)
        item = world.add("body", name=body, mocap=True, pos=list(parked))
        item.add("geom", name=geom, type="cylinder", material=mat,
                 size=_r([maze.food_radius, maze.food_height / 2]),
                 pos=_r([0, 0, maze.food_height / 2]), contype=0, conaffinity=0)
    _add_blocks(world, maze)
    x0, x1, y0, y1 = maze.layout_maze.bounds
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    world.add("camera", name=names.OVERVIEW_CAMERA,
              pos=_r([cx, cy, 2 * max(x1 - cx, y1 - cy) + 1]), xyaxes=[1, 0, 0, 0, 1, 0], fovy=60)


def _add_blocks(world: mjcf.Element, maze: MazeConfig) -> None:
    """One mocap box per block, a wall across its corridor, parked below the floor: the World
    moves it into place for the trials of a phase that sets it (so the rangefinders, the
    cameras and the wheels all meet it). Its turn across the corridor is fixed here."""
    hz = maze.wall_height / 2
    for i, b in enumerate(maze.layout_blocks.values()):
        half = np.radians(b.axis_deg) / 2
        body = world.add("body", name=names.block_body(i), mocap=True,
                         pos=list(block_parked(i)), quat=_r([np.cos(half), 0, 0, np.sin(half)]))
        body.add("geom", name=f"{names.block_body(i)}_box", type="box", material="wall",
                 size=_r([b.thickness / 2, b.span / 2, hz]), pos=_r([0, 0, hz]))


def _add_robot(root: mjcf.RootElement, maze: MazeConfig, robot: RobotConfig) -> None:
    asset = root.asset
    asset.add("material", name="robot", rgba=_r([ROBOT_GREY] * 3 + [1]), specular=0)
    x, y, heading = maze.start_pose
    half = np.radians(heading) / 2
    body = root.worldbody.add("body", name=names.ROBOT_BODY, pos=_r([x, y, robot.axle_height_m]),
                              quat=_r([np.cos(half), 0, 0, np.sin(half)]))
    body.add("freejoint", name=names.ROBOT_JOINT)
    r, h, m = robot.body_radius, robot.body_height, robot.body_mass
    # Centre of mass behind the axle, over the caster, so the robot never tips forward.
    body.add("inertial", pos=_r([-0.015, 0, 0.01]), mass=m,
             diaginertia=_r([m * (3 * r * r + h * h) / 12] * 2 + [m * r * r / 2]))
    g = ROBOT_GEOM_GROUP
    body.add("geom", name="chassis", type="cylinder", size=_r([r, h / 2]), pos=[0, 0, 0.01],
             material="robot", group=g, mass=0)
    # Frictionless caster: priority makes its condim=1 win over the floor's condim=3.
    cz = robot.caster_radius - robot.axle_height_m
    body.add("geom", name="caster", type="sphere", size=_r([robot.caster_radius]),
             pos=_r([-(r - robot.caster_radius - 0.01), 0, cz]), condim=1, priority=1,
             friction=[0, 0, 0], material="robot", group=g, mass=0)
    body.add("site", name=names.IMU_SITE, pos=[0, 0, 0.01], size=[0.01])
    cam_z = robot.camera_height_m - robot.axle_height_m
    for cam in camera_infos(robot):
        body.add("camera", name=cam.name, pos=_r([0, 0, cam_z]), xyaxes=_xyaxes(cam.yaw_deg),
                 fovy=_r([fovy_deg(cam)])[0], resolution=[cam.width, cam.height])
    ray_z = robot.range_height_m - robot.axle_height_m
    for spec in range_camera_specs(robot):
        body.add("camera", name=spec.name, pos=_r([0, 0, ray_z]), xyaxes=_xyaxes(spec.yaw_deg),
                 fovy=_r([spec.fovy_deg])[0], resolution=[spec.pixels, 1])
    for side, sign in (("left", 1.0), ("right", -1.0)):
        wheel = body.add("body", name=f"{side}_wheel", pos=_r([0, sign * robot.wheel_base / 2, 0]))
        wheel.add("joint", name=names.WHEEL_JOINTS[side], type="hinge", axis=[0, 1, 0],
                  damping=0.001, armature=robot.wheel_armature)
        wheel.add("geom", name=f"{side}_wheel", type="cylinder", zaxis=[0, 1, 0],
                  size=_r([robot.wheel_radius, robot.wheel_width / 2]), mass=robot.wheel_mass,
                  friction=_r([robot.wheel_friction, 0.005, 0.0001]), material="robot", group=g)
    w, tau = robot.max_wheel_speed, robot.max_wheel_torque
    for side in ("left", "right"):
        root.actuator.add("velocity", name=names.WHEEL_ACTUATORS[side],
                          joint=names.WHEEL_JOINTS[side], kv=robot.actuator_kv,
                          ctrlrange=_r([-w, w]), forcerange=_r([-tau, tau]))
        root.sensor.add("jointpos", name=names.ENCODERS[side], joint=names.WHEEL_JOINTS[side])
    root.sensor.add("gyro", name=names.GYRO, site=names.IMU_SITE)
    for spec in range_camera_specs(robot):
        root.sensor.add("rangefinder", name=f"{spec.name}_dist", camera=spec.name, data="dist")


def build_mjcf(maze: MazeConfig, robot: RobotConfig) -> mjcf.RootElement:
    """The whole scene as a dm_control MJCF element tree."""
    root = mjcf.RootElement(model=f"tamwg_{maze.preset}maze")
    root.compiler.angle = "radian"
    root.option.timestep = robot.timestep
    root.option.integrator = "implicitfast"
    vis = root.visual
    getattr(vis, "global").offwidth = max(640, robot.camera_width)
    getattr(vis, "global").offheight = max(480, robot.camera_height)
    vis.quality.offsamples = 0
    vis.headlight.ambient = [0.55] * 3
    vis.headlight.diffuse = [0.25] * 3
    vis.headlight.specular = [0, 0, 0]
    root.default.geom.rgba = [0.5, 0.5, 0.5, 1]
    _add_world(root, maze)
    _add_robot(root, maze, robot)
    return root


def build_xml(maze: MazeConfig | None = None, robot: RobotConfig | None = None) -> str:
    """Deterministic MJCF text for the two configs (defaults when None)."""
    root = build_mjcf(maze or MazeConfig(), robot or RobotConfig())
    return root.to_xml_string(precision=8, zero_threshold=1e-12) + "\n"
