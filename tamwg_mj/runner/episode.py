"""One trial as a sequence of decisions, for any agent: the trial's rules without its loop.

``run_trial`` (runner/trial.py) drives it with TAM-WG; the environments (tamwg_mj.envs) drive
it with whatever agent gives the actions. Both share the experimenter's view (which arm the
rat entered, where it ended) and when a trial ends: the rat has eaten, it stands in a dead end
after a move, or a limit (decisions, simulated time, wall clock, physics steps) is reached.
"""

from __future__ import annotations

import time

from perception.openings import opening_depth
from perception.percept import Percept
from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.config.mazeset import MAIN
from tamwg_mj.config.run import PhaseConfig, TrialConfig
from tamwg_mj.errors import TrialStopped
from tamwg_mj.model.agent import Decision
from tamwg_mj.runner.routes import PlaceLog, first_route, route_after_block
from tamwg_mj.runner.strategy import TrainedWay
from tamwg_mj.worlds.base import Sensed, TrialWorld

# A trial's outcomes: the world's ("food", "water", "arm_end"), the trial's limits ("timeout",
# "wall_limit") and the world's own limits ("step_limit", "unstable": TrialStopped).
ENDED = ("food", "water", "arm_end")  # the task's ends: terminal, not truncated


def perceives_dead_end(percept: Percept, depth: float) -> bool:
    """Nothing is open but the way back, and the wall ahead is nearer than an opening's
    ``depth``: a dead end."""
    return set(percept.openings_deg) <= {180.0} and percept.forward_clearance_m < depth


class TrialEpisode:
    """A trial from place ``start`` of ``maze``: ``begin`` senses at the start; after each
    decision at the current sensing, ``conclude`` says whether the trial is over; ``act``
    carries a decision out and senses again. A world's own limit (TrialStopped) goes to
    ``stopped``. The counts (decisions, arms, path) are the record's (runner/trial.py)."""

    def __init__(self, world: TrialWorld, maze: MazeConfig, phase: PhaseConfig,
                 trial_cfg: TrialConfig, *, trial: int, start: str, probe: bool = False,
                 maze_name: str = MAIN, trained: TrainedWay | None = None) -> None:
        self.world, self.maze, self.phase, self.trial_cfg = world, maze, phase, trial_cfg
        self.trial, self.start, self.probe, self.maze_name = trial, start, probe, maze_name
        self.trained = trained          # a probe's trained way: place or response (strategy.py)
        self.layout = maze.layout_maze
        self.pose = maze.place_pose(start)
        self.food_arm = phase.probe_food if probe else phase.food
        self.food = None if self.food_arm == "none" else self.food_arm
        self.water_arm = "none" if probe else phase.water
        self.water = None if self.water_arm == "none" else self.water_arm
        # Deprivation before the trial (Hirsh's sessions); a probe keeps its phase's.
        self.drive = phase.drive
        self.drive_levels = phase.drive_levels()
        self.depth = opening_depth(self.layout.corridor_width)
        self.start_arm = self.layout.arm_at(self.pose[0], self.pose[1])
        self.blocks = tuple(phase.blocks)
        self.log = PlaceLog(self.layout, [maze.layout_blocks[b] for b in self.blocks])
        self.arms: list[str] = []
        self.outcome: str | None = None
        self.end_place = "none"
        self.decisions = 0
        self.path_m = 0.0
        self.blocked = 0
        self.sim0: float | None = None
        self.sim_now = 0.0
        self.wall0 = time.perf_counter()
        self.sensed: Sensed | None = None

    @property
    def start_xy(self) -> tuple[float, float]:
        """Where the experimenter puts the rat (m): it anchors the model's DynamicRL."""
        return (self.pose[0], self.pose[1])

    @property
    def over(self) -> bool:
        return self.outcome is not None

    def begin(self) -> Sensed:
        """Put the rat, the food and the water in place, and sense at the start."""
        self.wall0 = time.perf_counter()
        food_xy = None if self.food is None else self.maze.food_xy(self.food)
        extra: dict = {"blocks": self.blocks}
        if self.water is not None:      # worlds without water need not take the keyword
            extra["water_xy"] = self.maze.food_xy(self.water)
        self.world.start_trial(food_xy=food_xy, start_pose=self.pose, trial=self.trial,
                               **extra)
        return self._sense()

    def _sense(self) -> Sensed:
        sensed = self.world.sense()
        self.sim0 = sensed.sim_time_s if self.sim0 is None else self.sim0
        self.sim_now = sensed.sim_time_s
        self.sensed = sensed
        return sensed

    def conclude(self, look_again: bool = False) -> bool:
        """One decision was made at the current sensing: count it, note the arm the rat is
        in, and end the trial if it is over. ``look_again``: the agent took this look as
        inconclusive and looks again (TAM-WG under sensor faults), so a dead end does not
        end the trial on it."""
        assert self.sensed is not None, "begin() first"
        sensed = self.sensed
        self.decisions += 1
        x, y, _ = sensed.true_pose
        self.log.at(x, y)
        arm = self.layout.arm_at(x, y)
        if arm is not None and arm != self.start_arm and arm not in self.arms:
            self.arms.append(arm)
        if sensed.food_eaten:
            self.outcome = "food"
        elif sensed.water_drunk:
            self.outcome = "water"
        elif self.decisions > 1 and not look_again and self.trial_cfg.end_at == "dead_end" \
                and perceives_dead_end(sensed.percept, self.depth):
            self.outcome = "arm_end"
            near = self.layout.nearest_end(x, y, within=self.layout.corridor_width)
            self.end_place = near.name if near is not None else "none"
        elif self.decisions >= self.trial_cfg.max_decisions or \
                self.sim_now - (self.sim0 or 0.0) >= self.trial_cfg.max_trial_sim_s:
            self.outcome = "timeout"
        elif time.perf_counter() - self.wall0 > self.trial_cfg.max_trial_wall_s:
            self.outcome = "wall_limit"
        if self.outcome == "food" and self.food is not None:
            self.end_place = self.food
        if self.outcome == "water" and self.water is not None:
            self.end_place = self.water
        return self.over

    def act(self, decision: Decision) -> Sensed:
        """Carry out ``decision`` (its heading, then its displacement) and sense again."""
        result = self.world.act(decision)
        self.path_m += result.distance_m
        self.blocked += result.status != "done"
        return self._sense()

    def stopped(self, stop: TrialStopped) -> None:
        """A limit inside the world ended the trial (physics steps, wall clock, instability)."""
        self.outcome = stop.outcome

    @property
    def choice(self) -> str:
        """The first arm entered (but the start's), or "none"."""
        return self.arms[0] if self.arms else "none"

    @property
    def places(self) -> list[str]:
        """The named places decided at, in order, and "block:NAME" where a block was met."""
        return list(self.log.entries)

    @property
    def routes(self) -> tuple[str, str]:
        """(the first route taken, the first route after the first block met), "none" each
        when there is none (``[[maze.routes]]``)."""
        routes = [(r.name, r.via) for r in self.maze.routes]
        return first_route(self.places, routes), route_after_block(self.places, routes)

    @property
    def terminal(self) -> bool:
        """Over by the task (food, water, a dead end), not cut short by a limit."""
        return self.outcome in ENDED

    @property
    def sim_time_s(self) -> float:
        return round(self.sim_now - (self.sim0 or 0.0), 6)

    @property
    def wall_time_s(self) -> float:
        return round(time.perf_counter() - self.wall0, 4)
