"""The run config: maze, model, protocol, seed and world, from one TOML file.

``configs/default.toml`` holds the defaults; README.md documents every key. A missing table or
key keeps its default here.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal, get_args

from tamwg_mj.config.loader import build, read_toml, require
from controllers.config import ControllerConfig
from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.config.robot import RobotConfig
from tamwg_mj.model.params import ModelParams


# How the feature detector layers are stepped (tamwg_mj.accel): compiled, or the model's numpy.
FdlBackend = Literal["numba", "numpy"]
FDL_BACKENDS: tuple[str, ...] = get_args(FdlBackend)


@dataclass(frozen=True)
class PhaseConfig:
    """One phase of the protocol."""

    name: str = "phase"            # shown in outputs (training / testing are scored)
    trials: int = 1                # number of trials (at most, with until_both_arms)
    food: Literal["none", "left", "right"] = "none"  # arm whose end holds food
    # Habituation ends early once the rat has been in both arms [paper 4.1].
    until_both_arms: bool = False  # end the phase once both arms were visited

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
    max_trial_sim_s: float = 120.0  # physics: sim-time limit of one trial

    def __post_init__(self) -> None:
        require(self.max_decisions >= 1, "max_decisions", "must be >= 1")
        require(self.max_trial_sim_s > 0, "max_trial_sim_s", "must be > 0 s")


@dataclass(frozen=True)
class PerceptionConfig:
    """What the physics robot senses with."""

    cameras: bool = True           # false: no rendering (no landmarks, no food sighting)
    look_for_food: bool = True     # false: the food detector is off (food never seen)


@dataclass(frozen=True)
class FaultConfig:
    """Sensor faults injected in the physics world (all off by default)."""

    range_noise_sigma: float = 0.0     # m, Gaussian noise on every range reading
    range_dropout_prob: float = 0.0    # a reading is lost (-1) with this probability
    camera_noise_sigma: float = 0.0    # grey levels, Gaussian pixel noise
    black_frame_prob: float = 0.0      # a camera delivers a black frame with this probability
    wheel_slip: float = 0.0            # relative odometry error per metre/radian moved

    def __post_init__(self) -> None:
        for key in ("range_noise_sigma", "camera_noise_sigma", "wheel_slip"):
            require(getattr(self, key) >= 0, key, f"must be >= 0, got {getattr(self, key)}")
        for key in ("range_dropout_prob", "black_frame_prob"):
            v = getattr(self, key)
            require(0 <= v <= 1, key, f"must be a probability in [0, 1], got {v}")

    @property
    def any(self) -> bool:
        return any(getattr(self, f) > 0 for f in ("range_noise_sigma", "range_dropout_prob",
                                                  "camera_noise_sigma", "black_frame_prob",
                                                  "wheel_slip"))


@dataclass(frozen=True)
class RunConfig:
    seed: int = 0                  # every random draw of the run follows from it
    world: Literal["physics", "kinematic"] = "physics"  # physics: MuJoCo robot; kinematic: NSL-like reference
    fdl_backend: FdlBackend = "numba"  # feature detector layers: compiled, or the numpy reference
    maze: MazeConfig = field(default_factory=MazeConfig)
    model: ModelParams = field(default_factory=ModelParams)
    trial: TrialConfig = field(default_factory=TrialConfig)
    phase: tuple[PhaseConfig, ...] = field(default_factory=_paper_protocol)
    robot: RobotConfig = field(default_factory=RobotConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    perception: PerceptionConfig = field(default_factory=PerceptionConfig)
    faults: FaultConfig = field(default_factory=FaultConfig)

    def __post_init__(self) -> None:
        require(isinstance(self.seed, int) and self.seed >= 0, "seed",
                f"must be an integer >= 0, got {self.seed!r}")
        require(self.world in ("physics", "kinematic"), "world",
                f"must be 'physics' or 'kinematic', got {self.world!r}")
        require(self.fdl_backend in FDL_BACKENDS, "fdl_backend",
                f"must be one of {FDL_BACKENDS}, got {self.fdl_backend!r}")
        require(len(self.phase) >= 1, "phase", "the protocol needs at least one [[phase]]")
        names = [p.name for p in self.phase]
        require(len(set(names)) == len(names), "phase", f"phase names repeat: {names}")


def load_run_config(path: str | Path | None = None, overrides: dict[str, Any] | None = None
                    ) -> RunConfig:
    """Read a run config (defaults when ``path`` is None) and apply CLI overrides."""
    cfg = build(RunConfig, read_toml(path) if path is not None else {})
    for key, value in (overrides or {}).items():
        if value is not None:
            cfg = replace(cfg, **{key: value})
    return cfg
