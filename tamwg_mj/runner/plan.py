"""What a trial of the protocol is before it runs: its maze, its start, and whether it is a
probe. Everything follows from the config, the phase and the trial's numbers, so a resumed
run plans the same trials."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.config.mazeset import maze_named, phase_maze, probe_maze
from tamwg_mj.config.run import PhaseConfig, RunConfig
from tamwg_mj.runner.strategy import TrainedWay
from tamwg_mj.runner.trial import arm_angle


@dataclass(frozen=True)
class TrialPlan:
    """One trial of the protocol, planned."""

    maze_name: str          # "main" ([maze]) or a [mazes.NAME] table
    maze: MazeConfig
    start: str              # the start place
    probe: bool
    trained: TrainedWay | None = None   # a probe's: what it is scored against (None: nothing)


def trial_start(cfg: RunConfig, phase: PhaseConfig, phase_trial: int, trial: int) -> str:
    """The start place of a regular trial: the phase's (in turn or drawn, seeded by the trial
    so a resumed run draws the same), else its maze's."""
    starts = phase.starts
    if not starts:
        maze = maze_named(cfg, phase_maze(phase))
        return maze.start_place or maze.layout_maze.start
    if phase.start_order == "random":
        rng = np.random.default_rng(np.random.SeedSequence([cfg.seed, trial, 0x57A7]))
        return starts[int(rng.integers(len(starts)))]
    return starts[(phase_trial - 1) % len(starts)]


def plan_trial(cfg: RunConfig, phase: PhaseConfig, phase_trial: int, trial: int) -> TrialPlan:
    """Trial ``phase_trial`` of ``phase`` (``trial`` over the run): a probe runs in the probe
    maze from the probe start, any other trial in the phase's maze from the phase's start."""
    if phase.is_probe(phase_trial):
        name = probe_maze(phase)
        maze = maze_named(cfg, name)
        start = phase.probe_start or maze.start_place or maze.layout_maze.start
        return TrialPlan(name, maze, start, True, trained_way(cfg, phase))
    name = phase_maze(phase)
    return TrialPlan(name, maze_named(cfg, name), trial_start(cfg, phase, phase_trial, trial),
                     False)


def arms_to_visit(cfg: RunConfig, phase: PhaseConfig) -> set[str]:
    """The arms a phase that runs until every arm was entered waits for: all but the start
    arms' of the phase's maze (probes do not count)."""
    maze = maze_named(cfg, phase_maze(phase))
    layout = maze.layout_maze
    starts = phase.starts or (maze.start_place or layout.start,)
    start_arms = {layout.arm_at(*maze.place_pose(s)[:2]) for s in starts}
    return set(layout.arms) - start_arms


def trained_way(cfg: RunConfig, phase: PhaseConfig) -> TrainedWay | None:
    """The way a phase trains: its food's arm end, and that arm's angle from the phase's
    (first) start; None without food."""
    if phase.food_place is None:
        return None
    maze = maze_named(cfg, phase_maze(phase))
    layout = maze.layout_maze
    start = phase.starts[0] if phase.starts else (maze.start_place or layout.start)
    goal = layout.place(phase.food_place)
    turn = arm_angle(layout, goal.arm, maze.place_pose(start)[2])
    if turn is None:
        return None
    return TrainedWay((goal.x, goal.y), turn, layout.corridor_width)
