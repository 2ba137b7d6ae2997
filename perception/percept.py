"""The Percept: what the detectors hand the model's perceptual schemas, one immutable record.

Conventions shared by every detector, the kinematic world and the model:
- bearings are degrees relative to the robot's heading, counter-clockwise positive (a positive
  bearing is to the robot's left), wrapped to [-180, 180);
- distances are metres from the robot's centre;
- openings are the available affordances for movement: turns in [-180, 180] that lead into free
  corridor (0 = straight on, +90 = turn left, -90 = turn right, 180 = the way back);
- ``flags`` say what was missing or lost (e.g. ``"camera_missing:cam_left"``, ``"black_frame:cam_front"``,
  ``"ranges_invalid"``); an empty tuple means every sensor delivered.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from perception.ahead import Stretch


@dataclass(frozen=True)
class LandmarkSighting:
    """One landmark post seen in the camera panorama."""

    name: str            # identity: the post's colour name (e.g. "red")
    bearing_deg: float
    distance_m: float
    confidence: float = 1.0


@dataclass(frozen=True)
class FoodSighting:
    """The food, seen in the camera panorama."""

    bearing_deg: float
    distance_m: float
    confidence: float = 1.0


@dataclass(frozen=True)
class Percept:
    """Everything the model perceives at one decision."""

    landmarks: tuple[LandmarkSighting, ...] = ()
    food: FoodSighting | None = None
    water: FoodSighting | None = None     # the second resource (thirst), seen like the food
    openings_deg: tuple[float, ...] = ()
    # Free distance along each opening (same order as openings_deg), metres.
    opening_clearance_m: tuple[float, ...] = ()
    # Free distance straight ahead (metres); the executor never plans past it.
    forward_clearance_m: float = 0.0
    # Along each opening (same order as openings_deg): the stretches of constant affordances
    # out to the wall or the look-ahead (perception.ahead); () when not judged.
    ahead: tuple[tuple[Stretch, ...], ...] = ()
    flags: tuple[str, ...] = field(default_factory=tuple)

    def landmark(self, name: str) -> LandmarkSighting | None:
        """The sighting of landmark ``name``, or None when it is not seen."""
        for sighting in self.landmarks:
            if sighting.name == name:
                return sighting
        return None
