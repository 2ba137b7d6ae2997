"""Place or response on a probe [Packard & McGaugh 1996]: a probe from another start than
training's tells the two apart. The rat that goes where the food was in training is a
*place* learner; the one that makes the trained turn (its arm at the same angle from the
start heading) a *response* learner, whatever place that turn leads to."""

from __future__ import annotations

import math
from dataclasses import dataclass

from tamwg_mj.maze import Maze

STRATEGIES = ("place", "response", "both", "other")


@dataclass(frozen=True)
class TrainedWay:
    """What a probe is scored against: its phase's food place and the turn to it from the
    phase's start, in the phase's own maze (the mazes of a run share the room's frame)."""

    goal_xy: tuple[float, float]    # the trained food's arm end, room frame (m)
    turn_deg: int                   # the trained arm's angle, clockwise from the start heading
    tolerance_m: float              # an arm end this near the goal is the trained place


def probe_strategy(trained: TrainedWay | None, layout: Maze, choice: str,
                   angle_deg: int | None) -> str:
    """"place", "response", "both" (a probe from the trained start cannot tell them apart),
    "other" (another arm, or none); "" when there is nothing to score against."""
    if trained is None:
        return ""
    end = next((p for p in layout.ends if p.arm == choice), None)
    place = end is not None and math.hypot(end.x - trained.goal_xy[0],
                                           end.y - trained.goal_xy[1]) <= trained.tolerance_m
    response = angle_deg is not None and angle_deg == trained.turn_deg
    return "both" if place and response else "place" if place else \
        "response" if response else "other"
