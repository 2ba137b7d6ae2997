"""The T-maze: its config and the geometry every world and detector derives from it.

Frame: x east, y north, metres; headings in degrees counter-clockwise from +x (north = 90).
The base corridor runs north along x = 0 from its closed south end at y = 0 to the junction, a
square of side ``corridor_width`` centred at (0, junction_y). The two arms leave the junction
west (left, seen from the start) and east (right) and end in closed walls.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from tamwg_mj.config.loader import require

# Colours known to the generator and to the detectors: name -> linear RGB in [0, 1].
# Hues are at least ~60 degrees apart, so HSV thresholds separate them robustly.
COLOURS: dict[str, tuple[float, float, float]] = {
    "red": (1.0, 0.0, 0.0),
    "yellow": (1.0, 1.0, 0.0),
    "green": (0.0, 1.0, 0.0),
    "cyan": (0.0, 1.0, 1.0),
    "blue": (0.0, 0.0, 1.0),
    "magenta": (1.0, 0.0, 1.0),
}
FOOD_COLOUR = "green"

# The robot's footprint radius (m): the maze must leave room for it (controllers/robot assets
# use the same figure; see tamwg_mj.config.robot).
ROBOT_RADIUS = 0.11


@dataclass(frozen=True)
class PostConfig:
    """One landmark post standing outside the maze."""

    name: str = "post"             # label in outputs and recordings
    x: float = 0.0                 # position (m), outside the maze
    y: float = 0.0                 # (m)
    colour: str = "red"            # its identity: red, yellow, cyan, blue or magenta
    radius: float = 0.1            # (m)
    height: float = 1.2            # (m), must stand clear above the walls

    def __post_init__(self) -> None:
        require(self.colour in COLOURS, "colour",
                f"unknown colour {self.colour!r}; known colours: {', '.join(COLOURS)}")
        require(self.colour != FOOD_COLOUR, "colour",
                f"{FOOD_COLOUR!r} is the food's colour; pick another for a post")
        require(self.radius > 0, "radius", f"must be > 0 m, got {self.radius}")
        require(self.height > 0, "height", f"must be > 0 m, got {self.height}")


def _default_posts() -> tuple[PostConfig, ...]:
    return (
        PostConfig(name="red_post", x=-1.9, y=3.4, colour="red"),
        PostConfig(name="blue_post", x=1.9, y=3.4, colour="blue"),
        PostConfig(name="yellow_post", x=1.1, y=0.4, colour="yellow"),
    )


@dataclass(frozen=True)
class MazeConfig:
    """Geometry of the T-maze, its start pose, food places and landmark posts.

    ``food_left`` / ``food_right`` default (when empty) to the centre of the last
    corridor-width square of each arm.
    """

    base_length: float = 2.0       # south wall to the junction's south edge (m)
    arm_length: float = 1.5        # junction edge to the arm's end wall (m)
    corridor_width: float = 0.5    # between the walls' inner faces (m)
    wall_height: float = 0.12      # low walls: posts stand above them (m)
    wall_thickness: float = 0.04   # (m)
    start: tuple[float, float, float] = (0.0, 0.25, 90.0)  # x, y (m), heading (deg)
    food_left: tuple[float, ...] = ()   # (x, y); () = arm end default
    food_right: tuple[float, ...] = ()  # (x, y); () = arm end default
    food_radius: float = 0.06      # green food cylinder (m)
    food_height: float = 0.12      # (m)
    posts: tuple[PostConfig, ...] = field(default_factory=_default_posts)

    def __post_init__(self) -> None:
        w = self.corridor_width
        require(w > 2 * ROBOT_RADIUS + 0.04, "corridor_width",
                f"{w} m is narrower than the robot needs ({2 * ROBOT_RADIUS + 0.04:.2f} m)")
        require(self.base_length >= 2 * ROBOT_RADIUS + 0.1, "base_length",
                f"{self.base_length} m is shorter than the robot needs "
                f"({2 * ROBOT_RADIUS + 0.1:.2f} m)")
        require(self.arm_length >= 2 * ROBOT_RADIUS + 0.1, "arm_length",
                f"{self.arm_length} m is shorter than the robot needs "
                f"({2 * ROBOT_RADIUS + 0.1:.2f} m)")
        require(self.wall_height > 0, "wall_height", f"must be > 0 m, got {self.wall_height}")
        require(self.wall_thickness > 0, "wall_thickness",
                f"must be > 0 m, got {self.wall_thickness}")
        require(self.food_radius > 0, "food_radius", f"must be > 0 m, got {self.food_radius}")
        require(self.food_height > 0, "food_height", f"must be > 0 m, got {self.food_height}")
        for key in ("food_left", "food_right"):
            value = getattr(self, key)
            require(len(value) in (0, 2), key, f"expected [x, y] or [], got {list(value)}")
            if value:
                require(self.inside(value[0], value[1], margin=self.food_radius), key,
                        f"({value[0]}, {value[1]}) is not inside the maze")
        sx, sy, _ = self.start
        require(self.inside(sx, sy, margin=ROBOT_RADIUS), "start",
                f"({sx}, {sy}) leaves no room for the robot inside the maze")
        require(len(self.posts) == 3, "posts", f"the T-maze has three posts, got {len(self.posts)}")
        seen: dict[str, str] = {}
        for i, post in enumerate(self.posts):
            require(post.colour not in seen, f"posts[{i}].colour",
                    f"{post.colour!r} is already the colour of post '{seen.get(post.colour)}'; "
                    "each post needs its own colour")
            seen[post.colour] = post.name
            clearance = post.radius + self.wall_thickness
            require(not self.inside(post.x, post.y, margin=-clearance), f"posts[{i}]",
                    f"post '{post.name}' at ({post.x}, {post.y}) stands inside the maze or its "
                    f"walls; move it at least {clearance:.2f} m outside the corridors")
            require(post.height > self.wall_height + 0.2, f"posts[{i}].height",
                    f"{post.height} m does not stand clear above the walls "
                    f"({self.wall_height} m); use > {self.wall_height + 0.2:.2f} m")

    # --- derived geometry -------------------------------------------------------------------
    @property
    def junction_y(self) -> float:
        """y of the junction's centre and of both arms' centre line."""
        return self.base_length + self.corridor_width / 2

    @property
    def arm_end_x(self) -> float:
        """|x| of the inner face of each arm's end wall."""
        return self.corridor_width / 2 + self.arm_length

    def food_position(self, arm: str) -> tuple[float, float]:
        """Where food is placed when the protocol puts it in ``arm`` ('left' or 'right')."""
        value = self.food_left if arm == "left" else self.food_right
        if value:
            return (float(value[0]), float(value[1]))
        sign = -1.0 if arm == "left" else 1.0
        return (sign * (self.arm_end_x - self.corridor_width / 2), self.junction_y)

    def corridors(self) -> list[tuple[float, float, float, float]]:
        """The free space as axis-aligned rectangles (xmin, xmax, ymin, ymax)."""
        h = self.corridor_width / 2
        return [
            (-h, h, 0.0, self.base_length + self.corridor_width),
            (-self.arm_end_x, self.arm_end_x, self.base_length, self.base_length + 2 * h),
        ]

    def inside(self, x: float, y: float, margin: float = 0.0) -> bool:
        """Is (x, y) in the free space, at least ``margin`` from every wall face?

        A negative margin grows the maze: ``inside(x, y, -r)`` is true within r of the corridors.
        """
        return any(x0 + margin <= x <= x1 - margin and y0 + margin <= y <= y1 - margin
                   for x0, x1, y0, y1 in self.corridors())

    def region(self, x: float, y: float) -> str:
        """Name of the maze place containing (x, y): base, junction, left_arm, right_arm, outside."""
        h = self.corridor_width / 2
        if not self.inside(x, y):
            return "outside"
        if y < self.base_length:
            return "base"
        if x < -h:
            return "left_arm"
        if x > h:
            return "right_arm"
        return "junction"


def wrap_deg(angle: float) -> float:
    """Wrap an angle in degrees to [-180, 180)."""
    return (angle + 180.0) % 360.0 - 180.0


def heading_vector(theta_deg: float) -> tuple[float, float]:
    """Unit vector of a heading in degrees."""
    t = math.radians(theta_deg)
    return (math.cos(t), math.sin(t))
