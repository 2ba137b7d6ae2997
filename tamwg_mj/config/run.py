"""The run config: maze, model, protocol, seed and world, from one TOML file.

``configs/default.toml`` holds the defaults; README.md documents every key. A missing table or
key keeps its default here.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

from tamwg_mj.config.loader import build, read_toml, require
from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.errors import ConfigError
from tamwg_mj.model.params import ModelParams


@dataclass(frozen=True)
class PhaseConfig:
    """One phase of the protocol."""

    name: str = "phase"
    trials: int = 1
    food: Literal["none", "left", "right"] = "none"
    # Habituation ends early once the rat has been in both arms [paper 4.1].
    until_both_arms: bool = False

    def __post_init__(self) -> None:
        require(bool(self.name), "name", "must not be empty")
        require(self.trials >= 1, "trials", f"must be >= 1, got {self.trials}")

    @property
    def food_arm(self) -> str | None:
        return None if self.food == "none" else self.food


def _paper_protocol() -> tuple[PhaseConfig, ...]:
    return (
        PhaseConfig("habituation", 8, "none", until_both_arms=True),
        PhaseConfig("training", 15, "left"),
        PhaseConfig("testing", 30, "right"),
    )


@dataclass(frozen=True)
class TrialConfig:
    """How a trial ends."""

    max_decisions: int = 25        # timeout: a trial that needs more ends as "timeout"
    reach_radius: float = 0.2      # m: food within this distance is eaten
    max_trial_sim_s: float = 120.0  # physics: sim-time limit of one trial

    def __post_init__(self) -> None:
        require(self.max_decisions >= 1, "max_decisions", "must be >= 1")
        require(self.reach_radius > 0, "reach_radius", "must be > 0 m")
        require(self.max_trial_sim_s > 0, "max_trial_sim_s", "must be > 0 s")


@dataclass(frozen=True)
class RunConfig:
    seed: int = 0
    world: Literal["physics", "kinematic"] = "physics"
    maze: MazeConfig = field(default_factory=MazeConfig)
    model: ModelParams = field(default_factory=ModelParams)
    trial: TrialConfig = field(default_factory=TrialConfig)
    phase: tuple[PhaseConfig, ...] = field(default_factory=_paper_protocol)
    # Tables owned by the physics layer (robot, controller, perception, faults) are kept as
    # plain tables here and validated by their own dataclasses when the physics world starts.
    robot: dict = field(default_factory=dict)
    controller: dict = field(default_factory=dict)
    perception: dict = field(default_factory=dict)
    faults: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        require(isinstance(self.seed, int) and self.seed >= 0, "seed",
                f"must be an integer >= 0, got {self.seed!r}")
        require(self.world in ("physics", "kinematic"), "world",
                f"must be 'physics' or 'kinematic', got {self.world!r}")
        require(len(self.phase) >= 1, "phase", "the protocol needs at least one [[phase]]")
        names = [p.name for p in self.phase]
        require(len(set(names)) == len(names), "phase", f"phase names repeat: {names}")


_PLAIN_TABLES = ("robot", "controller", "perception", "faults")


def load_run_config(path: str | Path | None = None, overrides: dict[str, Any] | None = None
                    ) -> RunConfig:
    """Read a run config (defaults when ``path`` is None) and apply CLI overrides."""
    data = read_toml(path) if path is not None else {}
    data = dict(data)
    plain = {}
    for key in _PLAIN_TABLES:
        if key in data:
            if not isinstance(data[key], dict):
                raise ConfigError(key, "expected a table")
            plain[key] = data.pop(key)
    cfg = build(RunConfig, data)
    if plain:
        cfg = replace(cfg, **plain)
    for key, value in (overrides or {}).items():
        if value is not None:
            cfg = replace(cfg, **{key: value})
    return cfg
