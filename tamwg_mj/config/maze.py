"""The ``[maze]`` table: which maze (a preset or a text layout), its sizes, the food and the
landmark posts around it. ``MazeConfig.layout`` is the ``Maze`` (tamwg_mj.maze) it builds.

Frame: x east, y north, metres; headings in degrees counter-clockwise from +x (north = 90).
Every preset starts from a closed end at y = 0 on x = 0, facing north.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import ClassVar, Literal

from perception.colour import FOOD_COLOUR, POST_COLOURS
from tamwg_mj.errors import ConfigError, check_label, check_ranges, require
from tamwg_mj.config.blocks import BlockConfig, RouteConfig, check_routes, resolve_blocks
from tamwg_mj.config.maze_presets import PRESETS, ROBOT_RADIUS, build_maze
from tamwg_mj.maze import Maze
from tamwg_mj.maze.blocks import Block
from tamwg_mj.maze.checks import check_places, check_reachable

# ROBOT_RADIUS: the nominal robot footprint (m); a run config checks the maze against its own.
MAX_POSTS = 8
Preset = Literal["t", "plus", "multiple_t", "radial", "text"]


def _finite(obj: object, *names: str) -> None:
    for name in names:
        v = getattr(obj, name)
        require(math.isfinite(v), name, f"must be a finite number, got {v}")


# Sizes a maze can have: beyond them the scene is no corridor maze a robot can run (or the
# renderer and the ray casts would cost unbounded time).
SANE_RANGES: dict[str, tuple[float, float, str]] = {
    "corridor_width": (0.0, 10.0, "m"), "base_length": (0.0, 100.0, "m"),
    "arm_length": (0.0, 100.0, "m"), "junctions": (1, 20, ""),
    "platform_radius": (0.0, 50.0, "m"), "wall_height": (0.0, 5.0, "m"),
    "wall_thickness": (0.0, 1.0, "m"), "food_radius": (0.0, 1.0, "m"),
    "food_height": (0.0, 5.0, "m"),
}


@dataclass(frozen=True)
class PostConfig:
    """One landmark post standing outside the maze."""

    name: str = "post"             # label in outputs and recordings
    x: float = 0.0                 # position (m), outside the maze
    y: float = 0.0                 # (m)
    colour: str = "red"            # its identity: red, orange, yellow, cyan, azure, blue, violet, magenta or rose
    radius: float = 0.1            # (m)
    height: float = 1.2            # (m), must stand clear above the walls

    def __post_init__(self) -> None:
        require(self.colour != FOOD_COLOUR, "colour",
                f"{FOOD_COLOUR!r} is the food's colour; pick another for a post")
        require(self.colour in POST_COLOURS, "colour",
                f"unknown colour {self.colour!r}; known colours: {', '.join(POST_COLOURS)}")
        _finite(self, "x", "y", "radius", "height")
        require(self.radius > 0, "radius", f"must be > 0 m, got {self.radius}")
        require(self.height > 0, "height", f"must be > 0 m, got {self.height}")
        check_ranges(self, {"x": (-1000.0, 1000.0, "m"), "y": (-1000.0, 1000.0, "m"),
                            "radius": (0.0, 5.0, "m"), "height": (0.0, 50.0, "m")})
        check_label(self.name, "name")


def _default_posts() -> tuple[PostConfig, ...]:
    return (
        PostConfig(name="red_post", x=-1.9, y=3.4, colour="red"),
        PostConfig(name="blue_post", x=1.9, y=3.4, colour="blue"),
        PostConfig(name="yellow_post", x=1.1, y=0.4, colour="yellow"),
    )


@dataclass(frozen=True)
class MazeConfig:
    """A maze, its start, food and landmark posts."""

    MULTILINE: ClassVar[tuple[str, ...]] = ("layout",)   # strings that may hold newlines

    preset: Preset = "t"           # t, plus, multiple_t, radial, or text (the layout below)
    corridor_width: float = 0.5    # between the walls' inner faces (m); text: the cell size
    base_length: float = 2.0       # t, multiple_t: start wall (stems: bend) to the junction's edge (m)
    arm_length: float = 1.5        # junction (radial: platform) edge to an arm's end wall (m)
    junctions: int = 2             # multiple_t: T units in a row
    arms: int = 8                  # radial: 2, 4 or 8 arms along the compass directions
    closed_arms: tuple[str, ...] = ()  # plus: an arm walled off at the centre, e.g. ["north"]: a T (start: south, else north)
    platform_radius: float = 0.0   # radial: apothem of the octagonal centre (m); 0 = smallest that keeps walls between the arms
    layout: str = ""               # text: rows of '#' (wall), '.' (floor), letters (places)
    place_names: tuple[str, ...] = ()  # text: "L=left" gives letter L the name left
    wall_height: float = 0.12      # low walls: posts stand above them (m)
    wall_thickness: float = 0.04   # (m)
    start: str | tuple[float, float, float] = ""  # start place, or [x, y (m), heading (deg)]; "" = the preset's (t: base)
    food_left: tuple[float, ...] = ()   # t: (x, y) of the food in the left arm; () = its end
    food_right: tuple[float, ...] = ()  # t: (x, y) of the food in the right arm; () = its end
    food_radius: float = 0.06      # green food cylinder (m)
    food_height: float = 0.12      # (m)
    posts: tuple[PostConfig, ...] = field(default_factory=_default_posts)
    # Walls a phase can set across a corridor, and routes to score trials by (detours).
    blocks: tuple[BlockConfig, ...] = ()  # [[maze.blocks]]: name, at (a digit of the layout, or [x, y])
    routes: tuple[RouteConfig, ...] = ()  # [[maze.routes]]: name, via = [choice place, next place]

    def __post_init__(self) -> None:
        _finite(self, "corridor_width", "base_length", "arm_length", "platform_radius",
                "wall_height", "wall_thickness", "food_radius", "food_height")
        self._check_preset_keys()
        check_ranges(self, SANE_RANGES)
        for key in ("corridor_width", "wall_height", "wall_thickness", "food_radius",
                    "food_height"):
            require(getattr(self, key) > 0, key, f"must be > 0 m, got {getattr(self, key)}")
        maze = self.layout_maze        # builds (and caches) the maze: its own errors first
        self._check_start(maze)
        self._check_food(maze)
        self._check_posts(maze)
        self.layout_blocks          # builds (and caches) the blocks: their errors here
        check_routes(self, maze)

    def _check_preset_keys(self) -> None:
        defaults = MazeConfig.__dataclass_fields__
        used = PRESETS[self.preset].keys
        for spec in PRESETS.values():
            for key in spec.keys:
                f = defaults[key]
                default = f.default_factory() if callable(f.default_factory) else f.default  # type: ignore[misc]
                if key not in used and getattr(self, key) != default:
                    users = [p for p, sp in PRESETS.items() if key in sp.keys]
                    raise ConfigError(key, f"applies to preset {' / '.join(users)} only, and "
                                      f"this maze is preset '{self.preset}': remove the key or "
                                      "change preset")

    # --- the maze -----------------------------------------------------------------------------
    @property
    def layout_maze(self) -> Maze:
        """The Maze this table describes (built once per distinct table)."""
        return _build(self)

    @property
    def layout_blocks(self) -> dict[str, Block]:
        """Each block's slab across its corridor, by name."""
        return _blocks(self)

    @property
    def start_place(self) -> str | None:
        """The start place's name, or None when the start is given as a pose."""
        if isinstance(self.start, tuple):
            return None
        return self.start or self.layout_maze.start

    @property
    def start_pose(self) -> tuple[float, float, float]:
        """The default start pose: the given one, or the start place's (facing out of it)."""
        if isinstance(self.start, tuple):
            return tuple(float(v) for v in self.start)  # type: ignore[return-value]
        return self.layout_maze.place(self.start_place).pose

    def place_pose(self, name: str) -> tuple[float, float, float]:
        """Where a trial starting at place ``name`` puts the rat."""
        if isinstance(self.start, tuple) and name == self.layout_maze.start:
            return self.start_pose      # the T's start given as a pose
        return self.layout_maze.place(name).pose

    def food_xy(self, place: str) -> tuple[float, float]:
        """Where food is placed when the protocol puts it at end place ``place``."""
        override = {"left": self.food_left, "right": self.food_right}.get(place, ())
        if self.preset == "t" and override:
            return (float(override[0]), float(override[1]))
        p = self.layout_maze.place(place)
        return (p.x, p.y)

    # --- checks -------------------------------------------------------------------------------
    def _check_start(self, maze: Maze) -> None:
        if isinstance(self.start, tuple):
            require(all(math.isfinite(v) for v in self.start), "start",
                    f"must be finite numbers, got {list(self.start)}")
            sx, sy, _ = self.start
            require(maze.inside(sx, sy, margin=ROBOT_RADIUS), "start",
                    f"({sx}, {sy}) leaves no room for the robot inside the maze")
            check_reachable(maze, (sx, sy))
            return
        name = self.start or maze.start
        if name not in maze.place_names:
            if self.preset == "text" and not self.start:
                raise ConfigError("start", f"the layout has no start: mark one dead end with "
                                  f"'{maze.start}' or name a place in start (places: "
                                  f"{', '.join(maze.place_names)})")
        check_places(maze, [name], "start", ends_only=True)
        p = maze.place(name)
        check_reachable(maze, (p.x, p.y))

    def _check_food(self, maze: Maze) -> None:
        for key in ("food_left", "food_right"):
            value = getattr(self, key)
            require(len(value) in (0, 2), key, f"expected [x, y] or [], got {list(value)}")
            if value:
                require(all(math.isfinite(v) for v in value), key, "must be finite numbers")
                require(maze.inside(value[0], value[1], margin=self.food_radius), key,
                        f"({value[0]}, {value[1]}) is not inside the maze")

    def _check_posts(self, maze: Maze) -> None:
        require(1 <= len(self.posts) <= MAX_POSTS, "posts",
                f"a maze has 1 to {MAX_POSTS} posts, got {len(self.posts)}")
        colours: dict[str, str] = {}
        names: set[str] = set()
        for i, post in enumerate(self.posts):
            require(post.colour not in colours, f"posts[{i}].colour",
                    f"{post.colour!r} is already the colour of post '{colours.get(post.colour)}'; "
                    "each post needs its own colour")
            colours[post.colour] = post.name
            require(post.name not in names, f"posts[{i}].name",
                    f"'{post.name}' names two posts; each post needs its own name")
            names.add(post.name)
            clearance = post.radius + self.wall_thickness
            require(not maze.inside(post.x, post.y, margin=-clearance), f"posts[{i}]",
                    f"post '{post.name}' at ({post.x}, {post.y}) stands inside the maze or its "
                    f"walls; move it at least {clearance:.2f} m outside the corridors")
            require(post.height > self.wall_height + 0.2, f"posts[{i}].height",
                    f"{post.height} m does not stand clear above the walls "
                    f"({self.wall_height} m); use > {self.wall_height + 0.2:.2f} m")


@lru_cache(maxsize=64)
def _build(cfg: MazeConfig) -> Maze:
    return build_maze(cfg)


@lru_cache(maxsize=64)
def _blocks(cfg: MazeConfig) -> dict[str, Block]:
    return {b.name: b for b in resolve_blocks(cfg, cfg.layout_maze)}
