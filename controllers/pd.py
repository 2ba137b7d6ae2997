"""PD heading control for a differential-drive robot (pure Python, no MuJoCo).

The turn rate is ``kp * error - kd * measured_rate``: the derivative acts on the measured yaw
rate (the gyro) rather than on the error, so a new target does not kick the wheels, and the
rate is clamped to ``max_rate``. Angles in degrees; errors wrapped to [-180, 180).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from perception.compass import wrap_deg


@dataclass(frozen=True)
class HeadingPD:
    """Heading -> turn-rate law. ``kp`` in 1/s, ``kd`` in s, ``max_rate_dps`` in deg/s."""

    kp: float
    kd: float
    max_rate_dps: float

    def turn_rate_dps(self, target_deg: float, heading_deg: float, rate_dps: float) -> float:
        """Commanded turn rate (deg/s, CCW positive) towards ``target_deg``."""
        error = wrap_deg(target_deg - heading_deg)
        rate = self.kp * error - self.kd * rate_dps
        return max(-self.max_rate_dps, min(self.max_rate_dps, rate))


def wheel_speeds(speed: float, turn_rate_dps: float, wheel_base: float) -> tuple[float, float]:
    """Rim speeds (left, right) in m/s for a forward speed (m/s) and a turn rate (deg/s)."""
    half = math.radians(turn_rate_dps) * wheel_base / 2
    return speed - half, speed + half
