"""Rat: the agent's view of its own state and of what it perceives [paper 3.1].

In NSL the Rat module held the true pose and computed distances and angles to food and
landmarks itself. Here those come from the robot's perception (a Percept) and odometry;
Rat turns them into what the other modules read: the heading as one of eight directions,
the movement since the last step (for DynamicRL), the landmarks by name, the food and water.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from perception.compass import heading_index as snapped_index, snap_turn
from perception.ahead import Stretch
from perception.percept import Percept


@dataclass(frozen=True)
class RatState:
    x: float
    y: float
    heading_deg: float
    heading_index: int                              # nearest of the 8 directions, 0 = east
    moved: tuple[float, float]                      # (dx, dy) since the last step
    turns: tuple[int, ...]                          # available turns, snapped to 45 degrees
    clearances: dict[int, float]                    # turn -> free distance along it
    landmarks: dict[str, tuple[float, float]]       # name -> (bearing deg, distance m)
    food_bearing: float | None
    food_distance: float | None
    ahead: dict[int, tuple[Stretch, ...]] = field(default_factory=dict)  # turn -> stretches
    water_bearing: float | None = None
    water_distance: float | None = None


class Rat:
    """Tracks odometry between steps and reads the percept."""

    def __init__(self) -> None:
        self._last_xy: tuple[float, float] | None = None

    def reset_trial(self) -> None:
        self._last_xy = None

    def take(self, state: RatState) -> RatState:
        """Take a look read by ``peek`` as this step's: the movement is counted from here (a
        look the rat repeats is read but not taken)."""
        self._last_xy = (state.x, state.y)
        return state

    def peek(self, percept: Percept, odometry: tuple[float, float, float]) -> RatState:
        """Read a look: the rat's state from the percept and odometry (``take`` makes it the
        step's)."""
        x, y, theta = (float(v) for v in odometry)
        moved = (0.0, 0.0) if self._last_xy is None else (x - self._last_xy[0], y - self._last_xy[1])
        heading_index = snapped_index(theta)
        # The model thinks in eight directions, so openings are snapped to 45 degrees; landmark
        # and food bearings stay relative to the actual heading (the schemas code them finely).
        turns: dict[int, float] = {}
        ahead: dict[int, tuple[Stretch, ...]] = {}
        n = len(percept.openings_deg)
        stretches = tuple(percept.ahead[:n]) + ((),) * max(0, n - len(percept.ahead))
        for turn, clear, st in zip(percept.openings_deg,
                                   _pad(percept.opening_clearance_m, n), stretches):
            t = snap_turn(turn)
            if clear >= turns.get(t, 0.0):
                ahead[t] = st
            turns[t] = max(turns.get(t, 0.0), clear)
        landmarks = {s.name: (s.bearing_deg, s.distance_m) for s in percept.landmarks}
        food, water = percept.food, percept.water
        return RatState(x, y, theta, heading_index, moved, tuple(sorted(turns)), turns, landmarks,
                        None if food is None else food.bearing_deg,
                        None if food is None else food.distance_m, ahead,
                        None if water is None else water.bearing_deg,
                        None if water is None else water.distance_m)


def _pad(values: tuple[float, ...], n: int) -> tuple[float, ...]:
    """Clearances may be missing (an unknown clearance is taken as one full step)."""
    if len(values) >= n:
        return values[:n]
    return tuple(values) + (math.inf,) * (n - len(values))
