"""Read the ``[maze]``, ``[robot]`` and ``[controller]`` tables of a --config TOML file."""

from __future__ import annotations

import difflib
from pathlib import Path

from controllers.config import ControllerConfig
from tamwg_mj.config.loader import build, read_toml
from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.config.robot import RobotConfig
from tamwg_mj.errors import ConfigError

TABLES = {"maze": MazeConfig, "robot": RobotConfig, "controller": ControllerConfig}


def load_world_configs(path: str | Path | None) -> tuple[MazeConfig, RobotConfig, ControllerConfig]:
    """The three configs (defaults without a file or for a missing table).

    Other top-level tables belong to other commands and are left alone, except names so
    close to one of ours that they are surely a typo (``[mazes]``).
    """
    data = read_toml(path) if path is not None else {}
    for key in data:
        close = difflib.get_close_matches(key, list(TABLES), n=1, cutoff=0.75)
        if key not in TABLES and close:
            raise ConfigError(key, f"unknown table (did you mean '[{close[0]}]'?)")
    parts = []
    for name, cls in TABLES.items():
        table = data.get(name, {})
        if not isinstance(table, dict):
            raise ConfigError(name, f"expected a table [{name}], got {type(table).__name__}")
        parts.append(build(cls, table, prefix=name))
    maze, robot, controller = parts
    return maze, robot, controller
