"""The run config: maze, model, protocol, seed and world, from one TOML file.

``configs/default.toml`` holds the defaults; README.md documents every key. A missing table or
key keeps its default here.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, ClassVar, Literal, Mapping, get_args

from controllers.config import ControllerConfig
from perception.colour import WATER_COLOUR
from tamwg_mj.config.loader import build, read_toml
from tamwg_mj.config.overrides import apply_settings, check_key
from tamwg_mj.errors import ConfigError, check_label, check_ranges, require
from tamwg_mj.maze.checks import check_places, check_reachable
from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.config.mazeset import (MAIN, check_mazes, maze_named, phase_maze, probe_maze,
                                     used_mazes)
from tamwg_mj.config.robot import RobotConfig
from tamwg_mj.model.params import ModelParams


# How the feature detector layers are stepped (tamwg_mj.accel): compiled, or the model's numpy.
FdlBackend = Literal["numba", "numpy"]
MAX_SEED = 2**63 - 1        # what a TOML integer (and so a run config's seed) can hold
FDL_BACKENDS: tuple[str, ...] = get_args(FdlBackend)
ControlBackend = Literal["numba", "python"]
CONTROL_BACKENDS: tuple[str, ...] = get_args(ControlBackend)


@dataclass(frozen=True)
class PhaseConfig:
    """One phase of the protocol: where trials start, where the food is, when it ends."""

    ALIASES: ClassVar[dict[str, str]] = {"until_both_arms": "until_all_arms"}

    name: str = "phase"            # shown in outputs (training / testing are scored)
    trials: int = 1                # number of trials (at most, with until_all_arms)
    food: str = "none"             # the arm end holding food: "none" or a place (t: left, right)
    start: str | tuple[str, ...] = ""  # start place, or a list of them; "" = the maze's start
    start_order: Literal["cycle", "random"] = "cycle"  # a list of starts: taken in turn, or drawn (seeded)
    # Habituation ends early once the rat has been in every arm [paper 4.1: "both arms"].
    until_all_arms: bool = False   # end the phase once every arm (but the start's) was entered
    maze: str = ""                 # the maze of its trials: a [mazes.NAME] table; "" = [maze]
    # Probe trials [O'Keefe 1983, as Guazzelli ran it]: scored apart, no food by default.
    probe_every: int = 0           # every k-th trial of the phase is a probe (0: none)
    probes: tuple[int, ...] = ()   # or these trials of the phase (1-based) are probes
    probe_maze: str = ""           # the maze of the probes: a [mazes.NAME] table; "" = the phase's
    probe_start: str = ""          # start place of a probe; "" = the probe maze's start
    probe_food: str = "none"       # the arm end holding food on a probe: "none" or a place
    blocks: tuple[str, ...] = ()   # blocks (names of [[maze.blocks]]) set across their corridors on every trial of the phase
    # Hunger and thirst [Hirsh 1978, as Guazzelli modelled it]: needs model.drives = ["hunger", "thirst"].
    water: str = "none"            # the arm end holding water: "none" or a place (no water on probes)
    drive: Literal["", "hunger", "thirst"] = ""  # deprived of this before every trial (the other sated); "": levels as they are
    deprived: float = 0.9          # the deprived drive's level at a trial's start, fraction of its maximum
    sated: float = 0.1             # the other drive's level at a trial's start, fraction of its maximum

    def __post_init__(self) -> None:
        check_label(self.name, "name")
        check_ranges(self, {"trials": (1, 100_000, ""), "probe_every": (0, 100_000, "")})
        require(bool(self.food), "food", 'must be "none" or a place name')
        require(bool(self.water), "water", 'must be "none" or a place name')
        require(self.water == "none" or self.water != self.food, "water",
                f"is at {self.water!r}, where the food is: put them at different arm ends")
        for key in ("deprived", "sated"):
            require(0.0 <= getattr(self, key) <= 1.0, key,
                    f"must be a fraction of the drive's maximum in [0, 1], got {getattr(self, key)}")
        if isinstance(self.start, tuple):
            require(len(self.start) >= 1 and all(self.start), "start",
                    "a list of starts needs at least one place name, none empty")
        self._check_probes()

    def _check_probes(self) -> None:
        require(not (self.probe_every and self.probes), "probes",
                "probe_every and probes are both set: keep one of them")
        require(self.probe_every <= self.trials, "probe_every",
                f"{self.probe_every} is more than the phase's {self.trials} trials, so no "
                "trial is a probe: lower it or raise trials")
        for k in self.probes:
            require(1 <= k <= self.trials, "probes", f"trial {k} is not a trial of the phase "
                    f"(1 to {self.trials}): list trial numbers within the phase")
        require(len(set(self.probes)) == len(self.probes), "probes",
                f"{list(self.probes)} lists a trial twice: list each once")
        require(bool(self.probe_food), "probe_food", 'must be "none" or a place name')
        if not (self.probe_every or self.probes):
            for key, default in (("probe_maze", ""), ("probe_start", ""),
                                 ("probe_food", "none")):
                require(getattr(self, key) == default, key, "is set but the phase has no "
                        "probes: set probe_every or probes, or remove the key")

    def is_probe(self, phase_trial: int) -> bool:
        """Is trial ``phase_trial`` (1-based) of this phase a probe?"""
        if self.probe_every:
            return phase_trial % self.probe_every == 0
        return phase_trial in self.probes

    @property
    def has_probes(self) -> bool:
        return bool(self.probe_every or self.probes)

    @property
    def food_place(self) -> str | None:
        return None if self.food == "none" else self.food

    @property
    def water_place(self) -> str | None:
        return None if self.water == "none" else self.water

    @property
    def goal(self) -> str:
        """The arm a trial is scored by: the water's when the rat is thirsty, else the food's."""
        return self.water if self.drive == "thirst" else self.food

    def drive_levels(self) -> dict[str, float] | None:
        """The drives' levels deprivation sets before each trial (None: as they are)."""
        if not self.drive:
            return None
        other = "thirst" if self.drive == "hunger" else "hunger"
        return {self.drive: self.deprived, other: self.sated}

    @property
    def starts(self) -> tuple[str, ...]:
        """The start places named here (empty: the maze's start)."""
        if isinstance(self.start, tuple):
            return self.start
        return (self.start,) if self.start else ()


def _paper_protocol() -> tuple[PhaseConfig, ...]:
    return (
        PhaseConfig("habituation", 8, "none", until_all_arms=True),
        PhaseConfig("training", 15, "left"),
        PhaseConfig("testing", 40, "right"),
    )


@dataclass(frozen=True)
class TrialConfig:
    """How a trial ends."""

    end_at: Literal["dead_end", "food"] = "dead_end"  # dead_end: when the rat perceives one (or eats); food: only when it eats
    max_decisions: int = 25        # timeout: a trial that needs more ends as "timeout"
    max_trial_sim_s: float = 120.0  # physics: sim-time limit of one trial
    max_trial_wall_s: float = 600.0  # wall-clock limit of one trial: it ends as "wall_limit"
    max_trial_physics_steps: int = 0  # physics steps of one trial (0: 2 x max_trial_sim_s / timestep); more end it as "step_limit"

    def __post_init__(self) -> None:
        check_ranges(self, {"max_decisions": (1, 1_000_000, ""),
                            "max_trial_sim_s": (1e-3, 86_400.0, "s"),
                            "max_trial_wall_s": (1e-3, 86_400.0, "s"),
                            "max_trial_physics_steps": (0, 10**10, "")})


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
        check_ranges(self, {"range_noise_sigma": (0.0, 10.0, "m"),
                            "camera_noise_sigma": (0.0, 255.0, "grey levels"),
                            "wheel_slip": (0.0, 1.0, "")})
        for key in ("range_dropout_prob", "black_frame_prob"):
            v = getattr(self, key)
            require(0 <= v <= 1, key, f"must be a probability in [0, 1], got {v}")

    @property
    def any(self) -> bool:
        return any(getattr(self, f) > 0 for f in ("range_noise_sigma", "range_dropout_prob",
                                                  "camera_noise_sigma", "black_frame_prob",
                                                  "wheel_slip"))


MAX_PHASES = 1000
# Model size limits (memory is refused before it is allocated; the default model is ~50 MB).
MAX_FDL_UNITS = 100_000
MAX_DRL_SIZE = 1000
MAX_MODEL_BYTES = 2 * 2**30


@dataclass(frozen=True)
class RunConfig:
    seed: int = 0                  # every random draw of the run follows from it
    world: Literal["physics", "kinematic"] = "physics"  # physics: MuJoCo robot; kinematic: NSL-like reference
    fdl_backend: FdlBackend = "numba"  # feature detector layers: compiled, or the numpy reference
    control_backend: ControlBackend = "numba"  # the physics robot's turn and move loops: compiled, or the Python reference
    checkpoint_every_s: float = 5.0  # wall seconds between checkpoints (and at each phase's end and the run's); 0: after every trial
    activity: bool = False         # write every decision's model activity to the run folder's activity/ (Parquet, one file per trial)
    maze: MazeConfig = field(default_factory=MazeConfig)
    # The maze of a phase or of its probes: the same room and posts as [maze] (one rat).
    mazes: dict[str, MazeConfig] = field(default_factory=dict, hash=False)  # more mazes, for phases and probes: [mazes.NAME] tables with the keys of [maze]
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
        require(self.control_backend in CONTROL_BACKENDS, "control_backend",
                f"must be one of {CONTROL_BACKENDS}, got {self.control_backend!r}")
        require(isinstance(self.checkpoint_every_s, (int, float)) and
                0.0 <= self.checkpoint_every_s <= 86400.0, "checkpoint_every_s",
                f"must be 0-86400 s, got {self.checkpoint_every_s!r}")
        require(len(self.phase) >= 1, "phase", "the protocol needs at least one [[phase]]")
        require(len(self.phase) <= MAX_PHASES, "phase",
                f"{len(self.phase)} phases; a protocol has at most {MAX_PHASES}")
        require(self.seed <= MAX_SEED, "seed", f"must be < 2^63, got {self.seed}")
        self._check_model_size()
        names = [p.name for p in self.phase]
        require(len(set(names)) == len(names), "phase", f"phase names repeat: {names}")
        check_mazes(self)
        self._check_maze_fits()
        self._check_drives()

    def _check_drives(self) -> None:
        """Water and thirst need a rat with a thirst drive, whose water no post looks like."""
        for i, phase in enumerate(self.phase):
            for key, used in (("water", phase.water != "none"), ("drive", bool(phase.drive))):
                require(not used or self.model.has_thirst, f"phase[{i}].{key}",
                        'needs a thirsty rat: set model.drives = ["hunger", "thirst"]')
        if self.model.has_thirst:
            for name in used_mazes(self):
                cyan = [p.name for p in maze_named(self, name).posts if p.colour == WATER_COLOUR]
                require(not cyan, "model.drives", f"the rat looks for {WATER_COLOUR} water, "
                        f"but post {(cyan or [''])[0]!r} is {WATER_COLOUR}: give it another "
                        "colour")

    def _check_model_size(self) -> None:
        """Refuse, before anything is allocated, a model too big to build: the feature
        detector layers hold units x inputs weights (float32), and building one draws two
        float64 arrays and a mask of that size at once."""
        f, s = self.model.fdl, self.model.schema
        require(f.units <= MAX_FDL_UNITS, "model.fdl.units",
                f"must be <= {MAX_FDL_UNITS}, got {f.units}")
        require(s.drl_size <= MAX_DRL_SIZE, "model.schema.drl_size",
                f"must be <= {MAX_DRL_SIZE} cells, got {s.drl_size}")
        inputs = [80, 80, s.drl_size ** 2] + [160] * len(self.maze.posts)
        need = f.units * (4 * sum(inputs) + 21 * max(inputs))
        require(need <= MAX_MODEL_BYTES, "model.fdl.units",
                f"{f.units} units with a {s.drl_size} x {s.drl_size} dynamic remapping layer "
                f"need about {need / 2**30:.1f} GiB; at most {MAX_MODEL_BYTES / 2**30:.0f} GiB "
                "are allowed: lower model.fdl.units or model.schema.drl_size")

    def _check_maze_fits(self) -> None:
        """Every maze against the robot, and the protocol's places against their mazes."""
        for name in used_mazes(self):
            self._check_robot_fits(name, maze_named(self, name))
        for i, phase in enumerate(self.phase):
            name = phase_maze(phase)
            m = maze_named(self, name)
            _blocks_of(name, m, phase.blocks, f"phase[{i}].blocks")
            if phase.has_probes and probe_maze(phase) != name:
                # A block stands in the maze of every trial of its phase, probes included.
                _blocks_of(probe_maze(phase), maze_named(self, probe_maze(phase)),
                           phase.blocks, f"phase[{i}].blocks")
            _places(name, m, phase.starts, f"phase[{i}].start")
            if phase.food_place is not None:
                _places(name, m, [phase.food_place], f"phase[{i}].food")
            if phase.water_place is not None:
                _places(name, m, [phase.water_place], f"phase[{i}].water")
            for start in phase.starts or (m.start_place or m.layout_maze.start,):
                p = m.layout_maze.place(start)
                check_reachable(m.layout_maze, (p.x, p.y))
            if phase.has_probes:
                name = probe_maze(phase)
                m = maze_named(self, name)
                if phase.probe_start:
                    _places(name, m, [phase.probe_start], f"phase[{i}].probe_start")
                if phase.probe_food != "none":
                    _places(name, m, [phase.probe_food], f"phase[{i}].probe_food")

    def _check_robot_fits(self, name: str, m: MazeConfig) -> None:
        maze, r = m.layout_maze, self.robot.body_radius
        table = "maze" if name == MAIN else f"mazes.{name}"
        require(m.corridor_width >= 2 * r + 0.04, f"{table}.corridor_width",
                f"{m.corridor_width} m is narrower than the robot needs "
                f"({2 * r + 0.04:.2f} m for a {r} m body radius)")
        if isinstance(m.start, tuple):
            require(maze.inside(m.start[0], m.start[1], margin=r), f"{table}.start",
                    f"({m.start[0]}, {m.start[1]}) leaves no room for the robot inside the maze")


def _blocks_of(name: str, maze: MazeConfig, blocks: Iterable[str], key: str) -> None:
    """Each block a phase names is a block of the maze its trials run in, named once."""
    blocks = list(blocks)
    known = maze.layout_blocks
    table = "maze" if name == MAIN else f"mazes.{name}"
    for b in blocks:
        require(b in known, key, f"unknown block {b!r} in {table}; its blocks: "
                f"{', '.join(known) or 'none'} (add a [[{table}.blocks]] table named {b!r})")
    require(len(set(blocks)) == len(blocks), key, f"{blocks} names a block twice: name "
            "each once")


def _places(name: str, maze: MazeConfig, places: Iterable[str], key: str) -> None:
    """The places a phase key names are arm ends of its maze (named in the error unless it
    is [maze])."""
    try:
        check_places(maze.layout_maze, places, key, ends_only=True)
    except ConfigError as exc:
        if name == MAIN:
            raise
        raise ConfigError(exc.key, f"in maze '{name}': {exc.problem}") from None


def load_run_config(path: str | Path | None = None, overrides: dict[str, Any] | None = None,
                    settings: Mapping[str, Any] | None = None) -> RunConfig:
    """Read a run config (defaults when ``path`` is None) and apply CLI overrides.

    ``settings``: dotted keys (``model.lesion``) set as if the file held them, so they are
    validated like the file; ``overrides`` (the --seed/--world flags) replace fields after."""
    return run_config_from(read_toml(path) if path is not None else {}, overrides, settings)


def run_config_from(data: dict[str, Any], overrides: dict[str, Any] | None = None,
                    settings: Mapping[str, Any] | None = None) -> RunConfig:
    """The run config of parsed TOML ``data`` (see ``load_run_config``)."""
    if settings:
        for key in settings:
            check_key(RunConfig, key)
        data = apply_settings(data, settings)
    cfg = build(RunConfig, data)
    for key, value in (overrides or {}).items():
        if value is not None:
            cfg = replace(cfg, **{key: value})
    return cfg
