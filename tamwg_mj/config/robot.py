"""The wheeled robot: body, wheels, sensors and simulation rates (TOML table ``[robot]``).

A differential-drive robot the size of ``ROBOT_RADIUS``: two driven wheels on the chassis'
lateral axis (velocity actuators), one frictionless caster behind, wheel encoders and a
yaw gyro. Three cameras give the rat's 320-degree field of view (the spec that perception is
written against lives in ``tamwg_mj.sim.cameras``); a fan of camera rangefinders gives a
360-degree ring of wall distances at ``range_height_m``.
"""

from __future__ import annotations

from dataclasses import dataclass

from tamwg_mj.errors import check_ranges, require
from tamwg_mj.config.maze import ROBOT_RADIUS


# Sane physical ranges: outside them MuJoCo's integrator goes unstable (a very light body on
# stiff servos, a huge mass) or a run costs unbounded time and memory (huge cameras, fans).
SANE_RANGES: dict[str, tuple[float, float, str]] = {
    "body_height": (0.005, 0.5, "m"), "body_mass": (0.1, 50.0, "kg"),
    "wheel_radius": (0.01, 0.2, "m"), "wheel_width": (0.002, 0.2, "m"),
    "wheel_base": (0.02, 1.0, "m"), "wheel_mass": (0.005, 5.0, "kg"),
    "wheel_friction": (0.0, 10.0, ""), "caster_radius": (0.002, 0.1, "m"),
    "actuator_kv": (1e-3, 10.0, "N m s/rad"), "max_wheel_speed": (0.1, 200.0, "rad/s"),
    "max_wheel_torque": (1e-3, 10.0, "N m"), "wheel_armature": (1e-5, 0.1, "kg m^2"),
    "camera_width": (8, 1024, "pixels"), "camera_height": (8, 1024, "pixels"),
    "camera_height_m": (0.0, 2.0, "m"), "range_height_m": (0.0, 2.0, "m"),
    "range_rays": (3, 1024, ""), "range_cameras": (3, 16, ""),
    "timestep": (1e-4, 0.01, "s"), "control_period": (1e-4, 1.0, "s"),
    "encoder_ticks_per_rev": (0, 1_000_000, ""), "wheel_radius_error": (0.0, 0.2, ""),
    "gyro_noise_dps": (0.0, 100.0, "deg/s"), "gyro_bias_dps": (0.0, 100.0, "deg/s"),
    "reach_radius": (0.01, 2.0, "m"),
}


@dataclass(frozen=True)
class RobotConfig:
    """Physical robot, sensors and simulation timing. Lengths m, masses kg, angles deg."""

    # --- body ------------------------------------------------------------------------------
    body_radius: float = ROBOT_RADIUS   # chassis cylinder = the footprint the maze checks
    body_height: float = 0.04           # chassis cylinder height; its top stays below the rays
    body_mass: float = 1.5             # kg
    wheel_radius: float = 0.035         # m
    wheel_width: float = 0.02           # m
    wheel_base: float = 0.18            # distance between the two wheels' mid-planes
    wheel_mass: float = 0.08            # kg
    wheel_friction: float = 1.0         # sliding friction: lower it to provoke wheel slip
    caster_radius: float = 0.015        # m, the passive caster sphere
    # --- actuators: velocity servos on the wheel hinges ------------------------------------
    actuator_kv: float = 0.5            # N m per (rad/s) of wheel speed error
    max_wheel_speed: float = 15.0       # rad/s (ctrlrange); 15 rad/s x 0.035 m = 0.525 m/s
    max_wheel_torque: float = 0.12      # N m (forcerange): weak enough to stall, not spin, at a wall
    wheel_armature: float = 0.001       # kg m^2: motor + gearbox inertia; without it the stiff
                                        # velocity servo chatters and the wheels slip when braking
    # --- cameras (three, fixed yaw offsets and 106.667 deg each: see tamwg_mj.sim.cameras) --
    camera_width: int = 160             # pixels of each of the three cameras
    camera_height: int = 120            # pixels
    camera_height_m: float = 0.10       # below the wall top, so walls hide the floor beyond
    # --- rangefinder fan -------------------------------------------------------------------
    range_height_m: float = 0.085       # above the wheel top, below the wall top
    range_rays: int = 64                # over 360 deg, split evenly over range_cameras
    range_cameras: int = 4              # each covers 360/range_cameras deg (must be < 180)
    # --- simulation timing -----------------------------------------------------------------
    timestep: float = 0.004             # physics step (s); implicitfast is stable here
    control_period: float = 0.02        # one World.step() by default (s)
    # --- odometry noise (drawn from the World's seeded generator) --------------------------
    encoder_ticks_per_rev: int = 2048   # quantisation of the wheel encoders
    wheel_radius_error: float = 0.003   # std of each wheel's calibration error (fraction)
    gyro_noise_dps: float = 0.5         # white noise on each gyro sample (deg/s)
    gyro_bias_dps: float = 0.1          # std of the constant gyro bias drawn at reset (deg/s)
    heading_from_walls: bool = True     # at each decision, correct the odometric heading from
                                        # the walls' directions in the range scan (a compass)
    # --- food ------------------------------------------------------------------------------
    reach_radius: float = 0.2           # robot centre within this of the food: it can eat

    def __post_init__(self) -> None:
        check_ranges(self, SANE_RANGES)
        for key in ("body_height", "body_mass", "wheel_radius", "wheel_width", "wheel_base",
                    "wheel_mass", "caster_radius", "actuator_kv", "max_wheel_speed",
                    "max_wheel_torque", "wheel_armature", "timestep", "control_period", "reach_radius"):
            value = getattr(self, key)
            require(value > 0, key, f"must be > 0, got {value}")
        require(0.05 <= self.body_radius <= ROBOT_RADIUS, "body_radius",
                f"must be in [0.05, {ROBOT_RADIUS}] m (the maze is checked against "
                f"ROBOT_RADIUS = {ROBOT_RADIUS} m), got {self.body_radius}")
        require(self.wheel_base / 2 + self.wheel_width / 2 <= self.body_radius, "wheel_base",
                f"wheels at +-{self.wheel_base / 2:.3f} m stick out of the body "
                f"(radius {self.body_radius} m); use wheel_base <= "
                f"{2 * self.body_radius - self.wheel_width:.3f}")
        require(self.wheel_friction >= 0, "wheel_friction", f"must be >= 0, got {self.wheel_friction}")
        require(self.camera_width >= 8 and self.camera_height >= 8, "camera_width",
                f"camera images must be at least 8x8, got {self.camera_width}x{self.camera_height}")
        wheel_top = 2 * self.wheel_radius
        require(self.range_height_m > wheel_top + 0.005, "range_height_m",
                f"{self.range_height_m} m would hit the wheels (top at {wheel_top:.3f} m); "
                f"raise it above {wheel_top + 0.005:.3f} m")
        require(self.range_height_m > self.chassis_top_m, "range_height_m",
                f"{self.range_height_m} m is inside the chassis (top at {self.chassis_top_m:.3f} m)")
        require(self.camera_height_m > self.chassis_top_m, "camera_height_m",
                f"{self.camera_height_m} m is inside the chassis (top at {self.chassis_top_m:.3f} m)")
        require(self.range_cameras >= 3, "range_cameras",
                f"need >= 3 to cover 360 deg with < 180 deg each, got {self.range_cameras}")
        require(self.range_rays >= self.range_cameras and self.range_rays % self.range_cameras == 0,
                "range_rays", f"must be a positive multiple of range_cameras "
                f"({self.range_cameras}), got {self.range_rays}")
        require(self.control_period >= self.timestep, "control_period",
                f"{self.control_period} s is shorter than the physics timestep {self.timestep} s")
        ratio = self.control_period / self.timestep
        require(abs(ratio - round(ratio)) < 1e-6, "control_period",
                f"must be a whole number of timesteps ({self.timestep} s), got {self.control_period}")
        require(self.encoder_ticks_per_rev >= 0, "encoder_ticks_per_rev",
                "must be >= 0 (0 = no quantisation)")
        for key in ("wheel_radius_error", "gyro_noise_dps", "gyro_bias_dps"):
            require(getattr(self, key) >= 0, key, f"must be >= 0, got {getattr(self, key)}")

    @property
    def axle_height_m(self) -> float:
        """Height of the wheel axles (and the chassis body frame) above the floor."""
        return self.wheel_radius

    @property
    def chassis_top_m(self) -> float:
        """Height of the chassis cylinder's top above the floor."""
        return self.axle_height_m + self.body_height / 2 + 0.01

    @property
    def substeps(self) -> int:
        """Physics steps per control period."""
        return int(round(self.control_period / self.timestep))

    @property
    def max_linear_speed(self) -> float:
        """Rim speed of a wheel at the actuators' speed limit (m/s)."""
        return self.max_wheel_speed * self.wheel_radius
