"""What the runner needs from a world: the contract the kinematic and physics worlds share."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from perception.percept import Percept
from tamwg_mj.model.agent import Decision


@dataclass(frozen=True)
class Sensed:
    """One decision's worth of sensing."""

    percept: Percept
    odometry: tuple[float, float, float]     # the rat's own pose estimate (x, y, heading deg)
    true_pose: tuple[float, float, float]    # for logging and outcomes only, never the model
    food_eaten: bool                         # the food was eaten at this step
    sim_time_s: float
    # Camera images (name -> HxWx3 uint8 RGB) when the world rendered them, else None.
    images: dict[str, np.ndarray] | None = None
    food_xy: tuple[float, float] | None = None  # where the food is (logging only)
    # The range fan the robot perceived (m, sorted by bearing; faults applied), when the
    # world has one (physics), else None.
    ranges: np.ndarray | None = None
    # The true poses at the control rate since the previous sensing, (N, 4): sim time (s),
    # x, y (m), heading (deg); for logging only. None when the world moves in one step
    # (kinematic: a turn in place, then a straight line).
    path: np.ndarray | None = None
    water_drunk: bool = False                # the water was drunk at this step
    water_xy: tuple[float, float] | None = None  # where the water is (logging only)


@dataclass(frozen=True)
class ActResult:
    """How the body carried out a decision."""

    status: str            # "done", "blocked" or "timeout"
    distance_m: float      # path length driven
    sim_time_s: float      # simulated time it took


class TrialWorld(Protocol):
    """A world the runner can put the rat in, sense and act through."""

    def start_trial(self, *, food_xy: tuple[float, float] | None,
                    start_pose: tuple[float, float, float], trial: int,
                    water_xy: tuple[float, float] | None = None,
                    blocks: tuple[str, ...] = ()) -> None:
        """Put the rat at the start (as the experimenter does), the food at ``food_xy`` and
        the water at ``water_xy`` (None: none); ``trial`` (1-based over the run) seeds the
        trial's sensor noise, so a resumed run draws the same; ``blocks``: the maze's blocks
        set for the trial (the others are out of the maze)."""

    def sense(self) -> Sensed:
        """Sense at the current pose; eats the food (drinks the water) within reach."""

    def act(self, decision: Decision) -> ActResult:
        """Carry out a decision: turn to its heading, then move its displacement."""

    def close(self) -> None:
        """Release resources."""
