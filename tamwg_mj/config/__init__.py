"""Configuration: TOML files loaded into frozen, validated dataclasses."""

from tamwg_mj.config.loader import build, read_toml, require, to_dict
from tamwg_mj.config.maze import MazeConfig, PostConfig

__all__ = ["MazeConfig", "PostConfig", "build", "read_toml", "require", "to_dict"]
