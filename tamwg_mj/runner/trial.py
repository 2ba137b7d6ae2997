"""One trial of the experiment: sense -> model step -> act, until food, a dead end or timeout.

The experimenter's view (which arm the rat is in, where it ended) comes from the maze and the
true pose; when the trial ends comes from what the rat perceives: it has eaten, or it stands
in a dead end (nothing open but the way back).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

from perception.openings import opening_depth
from perception.percept import Percept
from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.config.mazeset import MAIN
from tamwg_mj.config.run import PhaseConfig, TrialConfig
from tamwg_mj.errors import TrialStopped
from tamwg_mj.maze import Maze
from tamwg_mj.model.agent import Decision, FoodSignal, TamWgAgent
from tamwg_mj.worlds.base import Sensed, TrialWorld


@dataclass(frozen=True)
class TrialRecord:
    """One line of trials.jsonl."""

    phase: str
    phase_trial: int        # 1-based within the phase
    trial: int              # 1-based over the run
    food_arm: str           # the arm end holding food, or "none"
    choice: str             # the first arm entered (but the start's), or "none"
    rewarded: bool
    outcome: str            # "food", "arm_end" (a dead end), "timeout", or a limit: "wall_limit", "step_limit", "unstable"
    decisions: int
    sim_time_s: float
    wall_time_s: float
    path_length_m: float
    wg_nodes: int
    wg_edges: int
    affordance_states: int
    merges: int
    blocked_moves: int
    start: str = ""         # the start place
    end_place: str = "none"  # the end place where the trial ended, or "none"
    arms: list[str] = field(default_factory=list)   # every arm entered, in order
    probe: bool = False     # a probe trial: scored apart from the phase
    maze: str = MAIN        # the maze it ran in: "main" ([maze]) or a [mazes.NAME] table
    arm_angle_deg: int | None = None  # the choice's direction, clockwise from the start heading


def perceives_dead_end(percept: Percept, depth: float) -> bool:
    """Nothing is open but the way back, and the wall ahead is nearer than an opening's
    ``depth``: a dead end."""
    return set(percept.openings_deg) <= {180.0} and percept.forward_clearance_m < depth


# A hook the recorder uses: called after every model step with (sensed, decision, agent).
StepHook = Callable[[Sensed, Decision, TamWgAgent], None]


def arm_angle(layout: Maze, arm: str | None, start_heading_deg: float) -> int | None:
    """The direction of ``arm`` (out along its end stretch, from the maze into the dead end),
    in degrees CLOCKWISE from the start heading, in (-180, 180]: on a T from its base the left
    arm is -90, the right +90; None when no arm was entered."""
    end = None if arm is None else next((p for p in layout.ends if p.arm == arm), None)
    if end is None or end.heading_deg is None:
        return None
    # An end place faces out of its dead end: the arm runs the opposite way.
    cw = round((start_heading_deg - (end.heading_deg + 180.0)) % 360.0)
    return cw - 360 if cw > 180 else cw


def run_trial(world: TrialWorld, agent: TamWgAgent, maze: MazeConfig, phase: PhaseConfig,
              trial_cfg: TrialConfig, *, phase_trial: int, trial: int, start: str,
              on_step: StepHook | None = None, probe: bool = False,
              maze_name: str = MAIN) -> TrialRecord:
    """Run one trial from place ``start`` of ``maze`` (named ``maze_name``) and return its
    record; a probe has the phase's probe food (none by default) and is marked so."""
    wall0 = time.perf_counter()
    layout = maze.layout_maze
    pose = maze.place_pose(start)
    food_arm = phase.probe_food if probe else phase.food
    food = None if food_arm == "none" else food_arm
    world.start_trial(food_xy=None if food is None else maze.food_xy(food), start_pose=pose,
                      trial=trial)
    agent.reset_trial((pose[0], pose[1]))
    start_arm = layout.arm_at(pose[0], pose[1])
    depth = opening_depth(layout.corridor_width)
    arms: list[str] = []
    outcome, rewarded, end_place = "timeout", False, "none"
    decisions, path, blocked = 0, 0.0, 0
    sim0: float | None = None
    sim_now = 0.0
    try:
        while True:
            sensed = world.sense()
            sim0 = sensed.sim_time_s if sim0 is None else sim0
            sim_now = sensed.sim_time_s
            decision = agent.step(sensed.percept, sensed.odometry,
                                  FoodSignal(eaten=sensed.food_eaten))
            decisions += 1
            if on_step is not None:
                on_step(sensed, decision, agent)
            x, y, _ = sensed.true_pose
            arm = layout.arm_at(x, y)
            if arm is not None and arm != start_arm and arm not in arms:
                arms.append(arm)
            if sensed.food_eaten:
                outcome, rewarded = "food", True
                break
            # A dead end ends the trial once the rat takes it as one: not on a look it repeats
            # (under sensor faults a dead end it did not expect is looked at again).
            moved = decisions > 1
            if moved and not decision.look_again and trial_cfg.end_at == "dead_end" and \
                    perceives_dead_end(sensed.percept, depth):
                outcome = "arm_end"
                near = layout.nearest_end(x, y, within=layout.corridor_width)
                end_place = near.name if near is not None else "none"
                break
            if decisions >= trial_cfg.max_decisions or \
                    sim_now - sim0 >= trial_cfg.max_trial_sim_s:
                break
            if time.perf_counter() - wall0 > trial_cfg.max_trial_wall_s:
                outcome = "wall_limit"
                break
            result = world.act(decision)
            path += result.distance_m
            blocked += result.status != "done"
    except TrialStopped as stop:        # a limit inside the world (physics steps, wall clock)
        outcome = stop.outcome
    if outcome == "food" and food is not None:
        end_place = food
    nodes = agent.WorldGraphL
    return TrialRecord(
        phase=phase.name, phase_trial=phase_trial, trial=trial, food_arm=food_arm,
        choice=arms[0] if arms else "none", rewarded=rewarded, outcome=outcome,
        decisions=decisions, sim_time_s=round(sim_now - (sim0 or 0.0), 6),
        wall_time_s=round(time.perf_counter() - wall0, 4),
        path_length_m=round(path, 6), wg_nodes=nodes.n_nodes, wg_edges=nodes.n_arcs,
        affordance_states=agent.AffordancesSL.n_states, merges=nodes.merges,
        blocked_moves=blocked, start=start, end_place=end_place, arms=arms, probe=probe,
        maze=maze_name, arm_angle_deg=arm_angle(layout, arms[0] if arms else None, pose[2]))


def is_correct(record: TrialRecord) -> bool | None:
    """Did the rat choose the arm with food? None when there is no food, and on a probe
    (scored apart from its phase)."""
    if record.food_arm == "none" or record.probe:
        return None
    return record.choice == record.food_arm
