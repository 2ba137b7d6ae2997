"""The eight directions: one home for the angle conventions perception, the model, the worlds
and the controllers share.

Headings are degrees counter-clockwise from +x (east = 0, north = 90). The model thinks in
eight absolute directions, index j = 0..7 for 0, 45, ..., 315 degrees, and in turns that are
multiples of 45 degrees (counter-clockwise positive, 180 = the way back). Every rule that
snaps an angle to those directions lives here.
"""

from __future__ import annotations

import math

N_DIRECTIONS = 8
STEP_DEG = 45.0
# The eight relative turns an affordance can stand for (degrees, counter-clockwise positive).
TURNS_DEG = (-180.0, -135.0, -90.0, -45.0, 0.0, 45.0, 90.0, 135.0)
# Compass names of the eight directions, by index.
COMPASS = ("east", "northeast", "north", "northwest", "west", "southwest", "south", "southeast")


def wrap_deg(angle: float) -> float:
    """Wrap an angle in degrees to [-180, 180)."""
    return (angle + 180.0) % 360.0 - 180.0


def heading_vector(theta_deg: float) -> tuple[float, float]:
    """Unit vector of a heading in degrees."""
    t = math.radians(theta_deg)
    return (math.cos(t), math.sin(t))


def snap_turn(turn_deg: float) -> int:
    """The nearest of the eight turns (multiples of 45), with 180 for the way back."""
    t = int(round(turn_deg / STEP_DEG)) * 45
    t = ((t + 180) % 360) - 180
    return 180 if t == -180 else t


def turn_index(turn_deg: float) -> int:
    """The relative direction k (0..7, k x 45 degrees counter-clockwise) nearest a turn."""
    return int(round(turn_deg / STEP_DEG)) % N_DIRECTIONS


def heading_index(heading_deg: float) -> int:
    """The nearest of the eight absolute directions (0 = east)."""
    return int(round(heading_deg / STEP_DEG)) % N_DIRECTIONS


def snapped_heading(heading_deg: float) -> float:
    """The heading rounded to the nearest multiple of 45 degrees (not wrapped)."""
    return STEP_DEG * round(heading_deg / STEP_DEG)


def axis_offset(heading_deg: float) -> float:
    """Heading minus the heading snapped to 45 degrees: how far the body is off its direction."""
    return heading_deg - snapped_heading(heading_deg)


def direction_to_heading(direction: int) -> float:
    """Absolute heading in degrees of a direction index."""
    return float((direction % N_DIRECTIONS) * 45)


def relative_index(turn_deg: float) -> int:
    """Number of 45-degree steps of a turn, counter-clockwise positive, in [-3, 4]."""
    t = snap_turn(turn_deg)
    return int(round(t / STEP_DEG)) if t != 180 else 4


def absolute_direction(heading_idx: int, turn_deg: float) -> int:
    """The absolute direction index (0..7, 45 degrees each, 0 = east) after a turn."""
    return (heading_idx + relative_index(turn_deg)) % N_DIRECTIONS
