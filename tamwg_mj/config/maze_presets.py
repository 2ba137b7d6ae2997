"""The maze presets: each one's keys of the ``[maze]`` table and how it builds its Maze.

``PRESETS`` is the registry every preset goes through: the config refuses keys a preset does
not read, the tests build and run every entry, the README lists them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from tamwg_mj.errors import ConfigError, require
from tamwg_mj.maze import Maze, multiple_t, plus_maze, radial_maze, radial_platform, t_maze
from tamwg_mj.maze.presets import PLUS_ARMS
from tamwg_mj.maze import text_maze

if TYPE_CHECKING:
    from tamwg_mj.config.maze import MazeConfig

ROBOT_RADIUS = 0.11
MIN_LENGTH = 2 * ROBOT_RADIUS + 0.1   # shortest arm or base the robot turns round in (m)


@dataclass(frozen=True)
class PresetSpec:
    keys: tuple[str, ...]                   # the [maze] keys it reads beyond the common ones
    build: Callable[["MazeConfig"], Maze]
    about: str


def _lengths(cfg: "MazeConfig", *keys: str) -> None:
    for key in keys:
        require(getattr(cfg, key) >= MIN_LENGTH, key, f"{getattr(cfg, key)} m is shorter "
                f"than the robot needs ({MIN_LENGTH:.2f} m)")


def _t(cfg: "MazeConfig") -> Maze:
    _lengths(cfg, "base_length", "arm_length")
    return t_maze(cfg.corridor_width, cfg.base_length, cfg.arm_length)


def _plus(cfg: "MazeConfig") -> Maze:
    _lengths(cfg, "arm_length")
    for arm in cfg.closed_arms:
        require(arm in PLUS_ARMS, "closed_arms", f"{arm!r} is no arm of the plus maze: use "
                f"{', '.join(PLUS_ARMS)}")
    require(len(set(cfg.closed_arms)) == len(cfg.closed_arms), "closed_arms",
            f"{list(cfg.closed_arms)} names an arm twice: name each once")
    require(len(cfg.closed_arms) <= 1, "closed_arms", f"{list(cfg.closed_arms)} closes "
            f"{len(cfg.closed_arms)} arms; at most one may be closed (a T): keep one")
    return plus_maze(cfg.corridor_width, cfg.arm_length, cfg.closed_arms)


def _multiple_t(cfg: "MazeConfig") -> Maze:
    _lengths(cfg, "base_length", "arm_length")
    w = cfg.corridor_width
    require(1 <= cfg.junctions <= 8, "junctions", f"must be 1 to 8, got {cfg.junctions}")
    require(cfg.arm_length >= 1.5 * w, "arm_length",
            f"must leave room for the bend: use >= {1.5 * w:.2f} m")
    return multiple_t(w, cfg.base_length, cfg.arm_length, cfg.junctions)


def _radial(cfg: "MazeConfig") -> Maze:
    _lengths(cfg, "arm_length")
    w = cfg.corridor_width
    smallest = radial_platform(w, cfg.wall_thickness)
    a = cfg.platform_radius or smallest
    require(a >= smallest - 1e-9, "platform_radius",
            f"{a} m leaves no wall between neighbouring arms; use >= {smallest:.3f} m "
            "(or 0 for the smallest)")
    return radial_maze(w, cfg.arm_length, cfg.arms, a)


def _parse_names(pairs: tuple[str, ...]) -> dict[str, str]:
    out: dict[str, str] = {}
    for item in pairs:
        letter, sep, name = item.partition("=")
        if not sep or len(letter.strip()) != 1 or not name.strip():
            raise ConfigError("place_names", f"{item!r}: expected \"X=name\" (one letter, "
                              "a name)")
        out[letter.strip()] = name.strip()
    return out


def _text(cfg: "MazeConfig") -> Maze:
    require(bool(cfg.layout.strip()), "layout", "preset 'text' needs a layout: rows of '#' "
            "(wall), '.' (floor) and letters (places)")
    return text_maze(cfg.layout, cfg.corridor_width, _parse_names(cfg.place_names),
                     start=cfg.start if isinstance(cfg.start, str) and cfg.start else "S")


PRESETS: dict[str, PresetSpec] = {
    "t": PresetSpec(("base_length", "arm_length", "food_left", "food_right"), _t,
                    "a T: base north from the start, arms left (west) and right (east)"),
    "plus": PresetSpec(("arm_length", "closed_arms"), _plus, "a cross: arms north, east, "
                       "south, west (one may be closed); start south"),
    "multiple_t": PresetSpec(("base_length", "arm_length", "junctions"), _multiple_t,
                             "T units in a row, a dead end (cul<k>) at each, the goal last"),
    "radial": PresetSpec(("arm_length", "arms", "platform_radius"), _radial,
                         "2, 4 or 8 arms from an octagonal platform; start south"),
    "text": PresetSpec(("layout", "place_names"), _text,
                       "any grid maze written as text (labmaze style)"),
}


def build_maze(cfg: "MazeConfig") -> Maze:
    """The Maze of a [maze] table."""
    return PRESETS[cfg.preset].build(cfg)
