"""Gains, speeds, tolerances and limits of the heading controller and the motion executor.

TOML table ``[controller]``. Angles in degrees, lengths in metres, times in seconds of sim time.
"""

from __future__ import annotations

from dataclasses import dataclass

from tamwg_mj.errors import check_ranges, require


# Sane ranges: beyond them a turn or a move can take unbounded time (a timeout of hours,
# a tolerance no heading ever meets) or the PD loop chatters.
SANE_RANGES: dict[str, tuple[float, float, str]] = {
    "turn_kp": (0.0, 100.0, "1/s"), "turn_kd": (0.0, 10.0, "s"),
    "hold_kp": (0.0, 100.0, "1/s"), "hold_kd": (0.0, 10.0, "s"),
    "max_turn_rate_dps": (0.0, 3600.0, "deg/s"), "heading_tol_deg": (0.0, 45.0, "deg"),
    "rate_tol_dps": (0.0, 360.0, "deg/s"), "settle_s": (0.0, 10.0, "s"),
    "cruise_speed": (0.0, 5.0, "m/s"), "min_speed": (0.0, 5.0, "m/s"),
    "accel": (0.0, 100.0, "m/s^2"), "distance_kp": (0.0, 100.0, "1/s"),
    "distance_tol": (0.0, 0.5, "m"), "stop_distance_m": (0.0, 5.0, "m"),
    "range_check_steps": (1, 1000, ""), "front_cone_deg": (0.0, 90.0, "deg"),
    "stall_window_s": (0.0, 60.0, "s"), "stall_min_progress_m": (0.0, 1.0, "m"),
    "stall_min_turn_deg": (0.0, 90.0, "deg"), "turn_timeout_s": (0.0, 600.0, "s"),
    "move_timeout_factor": (0.0, 100.0, ""), "move_timeout_margin_s": (0.0, 600.0, "s"),
}


@dataclass(frozen=True)
class ControllerConfig:
    """PD heading control and the executor's stopping rules."""

    # --- PD on heading: turn rate = kp * error - kd * measured rate ------------------------
    turn_kp: float = 5.0              # (rad/s) per rad of heading error, turning in place
    turn_kd: float = 0.15             # s: damps the rate (derivative on measurement, no kick)
    hold_kp: float = 4.0              # heading hold while driving straight
    hold_kd: float = 0.05             # s: damping while holding a heading
    max_turn_rate_dps: float = 200.0  # clamp on the commanded turn rate
    heading_tol_deg: float = 1.5      # a turn is done within this ...
    rate_tol_dps: float = 5.0         # ... and turning slower than this ...
    settle_s: float = 0.06            # ... for this long
    # --- translation -----------------------------------------------------------------------
    cruise_speed: float = 0.3         # m/s
    min_speed: float = 0.03           # m/s: creep speed near the goal (avoids a slow tail)
    accel: float = 1.0                # m/s^2 ramp up from rest
    distance_kp: float = 2.5          # (m/s) per m to go: slows down near the goal
    distance_tol: float = 0.002       # m
    # --- blocked ---------------------------------------------------------------------------
    stop_distance_m: float = 0.15     # range ahead (from the centre) below this: blocked
    range_check_steps: int = 3        # read the range fan every this many control periods
    front_cone_deg: float = 10.0      # rays within this of straight ahead count as "ahead"
    stall_window_s: float = 0.5       # wheels commanded this long ...
    stall_min_progress_m: float = 0.01   # ... with less odometry progress than this: stalled
    stall_min_turn_deg: float = 2.0      # (the same while turning in place)
    # --- timeouts --------------------------------------------------------------------------
    turn_timeout_s: float = 5.0       # a turn taking longer ends as timeout
    move_timeout_factor: float = 2.0  # allow factor x (distance / cruise_speed) ...
    move_timeout_margin_s: float = 3.0   # ... plus this

    def __post_init__(self) -> None:
        check_ranges(self, SANE_RANGES)
        for key in ("turn_kp", "hold_kp", "max_turn_rate_dps", "heading_tol_deg", "rate_tol_dps",
                    "cruise_speed", "min_speed", "accel", "distance_kp", "distance_tol",
                    "stall_window_s", "turn_timeout_s", "move_timeout_factor",
                    "front_cone_deg"):
            value = getattr(self, key)
            require(value > 0, key, f"must be > 0, got {value}")
        for key in ("turn_kd", "hold_kd", "settle_s", "stop_distance_m", "stall_min_progress_m",
                    "stall_min_turn_deg", "move_timeout_margin_s"):
            value = getattr(self, key)
            require(value >= 0, key, f"must be >= 0, got {value}")
        require(self.range_check_steps >= 1, "range_check_steps",
                f"must be >= 1, got {self.range_check_steps}")
        require(self.min_speed <= self.cruise_speed, "min_speed",
                f"{self.min_speed} m/s exceeds cruise_speed {self.cruise_speed} m/s")
