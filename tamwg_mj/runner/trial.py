"""One trial of the experiment: sense -> model step -> act, until food, a dead end or timeout.

The experimenter's view (which arm the rat is in, where it ended) comes from the maze and the
true pose; when the trial ends comes from what the rat perceives: it has eaten, or it stands
in a dead end (nothing open but the way back).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.config.mazeset import MAIN
from tamwg_mj.config.run import PhaseConfig, TrialConfig
from tamwg_mj.errors import TrialStopped
from tamwg_mj.maze import Maze
from tamwg_mj.model.agent import Decision, FoodSignal, TamWgAgent
from tamwg_mj.runner.episode import TrialEpisode, perceives_dead_end  # noqa: F401
from tamwg_mj.runner.strategy import TrainedWay, probe_strategy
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
    blocks: list[str] = field(default_factory=list)  # the blocks set on the trial
    places: list[str] = field(default_factory=list)  # named places decided at, "block:NAME" where one was met
    route: str = "none"     # the first route taken ([[maze.routes]]), or "none"
    route_after_block: str = "none"  # the first route after the rat first met a block, or "none"
    water_arm: str = "none"  # the arm end holding water, or "none"
    drive: str = ""          # the drive the rat was deprived of ("hunger", "thirst"), or ""
    strategy: str = ""      # a probe's: "place", "response", "both", "other" (runner/strategy.py); "" = not scored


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
              maze_name: str = MAIN, trained: TrainedWay | None = None) -> TrialRecord:
    """Run one trial of TAM-WG from place ``start`` of ``maze`` (named ``maze_name``) and
    return its record; a probe has the phase's probe food (none by default) and is marked so."""
    episode = TrialEpisode(world, maze, phase, trial_cfg, trial=trial, start=start,
                           probe=probe, maze_name=maze_name, trained=trained)
    agent.reset_trial(episode.start_xy, episode.drive_levels, probe=episode.probe)
    try:
        sensed = episode.begin()
        while True:
            decision = agent.step(sensed.percept, sensed.odometry,
                                  FoodSignal(eaten=sensed.food_eaten,
                                             drank=sensed.water_drunk))
            if on_step is not None:
                on_step(sensed, decision, agent)
            if episode.conclude(look_again=decision.look_again):
                break
            sensed = episode.act(decision)
    except TrialStopped as stop:        # a limit inside the world (physics steps, wall clock)
        episode.stopped(stop)
    return trial_record(episode, agent, phase_trial)


def trial_record(episode: TrialEpisode, agent: TamWgAgent, phase_trial: int) -> TrialRecord:
    """The record of a finished trial; the graph's counts come from ``agent`` (TAM-WG), or
    are 0 for an agent without one."""
    nodes = getattr(agent, "WorldGraphL", None)
    states = getattr(agent, "AffordancesSL", None)
    arms = list(episode.arms)
    route, detour = episode.routes
    angle = arm_angle(episode.layout, arms[0] if arms else None, episode.pose[2])
    return TrialRecord(
        phase=episode.phase.name, phase_trial=phase_trial, trial=episode.trial,
        food_arm=episode.food_arm, choice=episode.choice,
        rewarded=episode.outcome in ("food", "water"),
        outcome=episode.outcome or "timeout", decisions=episode.decisions,
        sim_time_s=episode.sim_time_s, wall_time_s=episode.wall_time_s,
        path_length_m=round(episode.path_m, 6),
        wg_nodes=nodes.n_nodes if nodes else 0, wg_edges=nodes.n_arcs if nodes else 0,
        affordance_states=states.n_states if states else 0,
        merges=nodes.merges if nodes else 0, blocked_moves=episode.blocked,
        start=episode.start, end_place=episode.end_place, arms=arms, probe=episode.probe,
        maze=episode.maze_name, arm_angle_deg=angle,
        blocks=list(episode.blocks), places=episode.places, route=route,
        route_after_block=detour, water_arm=episode.water_arm, drive=episode.drive,
        strategy=probe_strategy(episode.trained, episode.layout, episode.choice, angle)
        if episode.probe else "")


def goal_arm(record: TrialRecord) -> str:
    """The arm a trial is scored by: the water's when the rat was thirsty, else the food's."""
    return record.water_arm if record.drive == "thirst" else record.food_arm


def is_correct(record: TrialRecord) -> bool | None:
    """Did the rat choose the arm of what it was deprived of (the food, unless thirsty)?
    None when there is no such arm, and on a probe (scored apart from its phase)."""
    goal = goal_arm(record)
    if goal == "none" or record.probe:
        return None
    return record.choice == goal
