"""One trial of the experiment: sense -> model step -> act, until food, an arm end or timeout."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.config.run import PhaseConfig, TrialConfig
from tamwg_mj.model.agent import Decision, FoodSignal, TamWgAgent
from tamwg_mj.worlds.base import Sensed, TrialWorld


@dataclass(frozen=True)
class TrialRecord:
    """One line of trials.jsonl."""

    phase: str
    phase_trial: int        # 1-based within the phase
    trial: int              # 1-based over the run
    food_arm: str           # "left", "right" or "none"
    choice: str             # first arm entered: "left", "right" or "none"
    rewarded: bool
    outcome: str            # "food", "arm_end" or "timeout"
    decisions: int
    sim_time_s: float
    wall_time_s: float
    path_length_m: float
    wg_nodes: int
    wg_edges: int
    affordance_states: int
    merges: int
    blocked_moves: int


def at_arm_end(maze: MazeConfig, x: float, y: float) -> bool:
    """In the last corridor-width square of an arm."""
    region = maze.region(x, y)
    return region in ("left_arm", "right_arm") and abs(x) >= maze.arm_end_x - maze.corridor_width


# A hook the recorder uses: called after every model step with (sensed, decision, agent).
StepHook = Callable[[Sensed, Decision, TamWgAgent], None]


def run_trial(world: TrialWorld, agent: TamWgAgent, maze: MazeConfig, phase: PhaseConfig,
              trial_cfg: TrialConfig, *, phase_trial: int, trial: int,
              on_step: StepHook | None = None) -> TrialRecord:
    """Run one trial from the start pose and return its record."""
    wall0 = time.perf_counter()
    world.start_trial(food_arm=phase.food_arm, start_pose=maze.start, trial=trial)
    agent.reset_trial((maze.start[0], maze.start[1]))
    choice, outcome, rewarded = "none", "timeout", False
    decisions, path, blocked = 0, 0.0, 0
    sim0: float | None = None
    sim_now = 0.0
    while True:
        sensed = world.sense()
        sim0 = sensed.sim_time_s if sim0 is None else sim0
        sim_now = sensed.sim_time_s
        decision = agent.step(sensed.percept, sensed.odometry, FoodSignal(eaten=sensed.food_eaten))
        decisions += 1
        if on_step is not None:
            on_step(sensed, decision, agent)
        x, y, _ = sensed.true_pose
        region = maze.region(x, y)
        if choice == "none" and region in ("left_arm", "right_arm"):
            choice = "left" if region == "left_arm" else "right"
        if sensed.food_eaten:
            outcome, rewarded = "food", True
            break
        if at_arm_end(maze, x, y):
            outcome = "arm_end"
            break
        if decisions >= trial_cfg.max_decisions or sim_now - sim0 >= trial_cfg.max_trial_sim_s:
            break
        result = world.act(decision)
        path += result.distance_m
        blocked += result.status != "done"
    nodes = agent.WorldGraphL
    return TrialRecord(
        phase=phase.name, phase_trial=phase_trial, trial=trial, food_arm=phase.food,
        choice=choice, rewarded=rewarded, outcome=outcome, decisions=decisions,
        sim_time_s=round(sim_now - (sim0 or 0.0), 6),
        wall_time_s=round(time.perf_counter() - wall0, 4),
        path_length_m=round(path, 6), wg_nodes=nodes.n_nodes, wg_edges=nodes.n_arcs,
        affordance_states=agent.AffordancesSL.n_states, merges=nodes.merges,
        blocked_moves=blocked)


def is_correct(record: TrialRecord) -> bool | None:
    """Did the rat choose the arm with food? None when there is no food."""
    if record.food_arm == "none":
        return None
    return record.choice == record.food_arm


