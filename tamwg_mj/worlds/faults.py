"""Sensor faults for the physics world, as a real robot's sensors misbehave (pure numpy).

Each function takes the clean sensor array and a seeded Generator and returns a faulty copy;
with every fault at 0 nothing is drawn, so runs without faults are unaffected.
"""

from __future__ import annotations

import math

import numpy as np

from tamwg_mj.config.run import FaultConfig


def faulty_ranges(ranges: np.ndarray, faults: FaultConfig, rng: np.random.Generator) -> np.ndarray:
    """Gaussian range noise and dropped readings (-1, as a rangefinder's 'no hit')."""
    out = np.array(ranges, dtype=float)
    if faults.range_noise_sigma > 0:
        valid = out >= 0
        out[valid] = np.maximum(out[valid] + rng.normal(0.0, faults.range_noise_sigma,
                                                        int(valid.sum())), 0.0)
    if faults.range_dropout_prob > 0:
        out[rng.random(out.shape) < faults.range_dropout_prob] = -1.0
    return out


def faulty_images(images: dict[str, np.ndarray], faults: FaultConfig,
                  rng: np.random.Generator) -> dict[str, np.ndarray]:
    """Black frames and pixel noise."""
    if faults.camera_noise_sigma <= 0 and faults.black_frame_prob <= 0:
        return images
    out = {}
    for name, img in images.items():
        if faults.black_frame_prob > 0 and rng.random() < faults.black_frame_prob:
            out[name] = np.zeros_like(img)
            continue
        if faults.camera_noise_sigma > 0:
            noisy = img.astype(np.int16) + rng.normal(0.0, faults.camera_noise_sigma,
                                                      img.shape).astype(np.int16)
            img = np.clip(noisy, 0, 255).astype(np.uint8)
        out[name] = img
    return out


class OdometrySlip:
    """Wheel slip: each movement adds a random error proportional to its size."""

    def __init__(self, slip: float) -> None:
        self.slip = slip
        self.error = np.zeros(3)          # accumulated (dx, dy, dtheta_deg)
        self.last: tuple[float, float, float] | None = None

    def reset(self) -> None:
        self.error[:] = 0.0
        self.last = None

    def __call__(self, odom: tuple[float, float, float],
                 rng: np.random.Generator) -> tuple[float, float, float]:
        if self.slip <= 0:
            return odom
        if self.last is not None:
            dx, dy = odom[0] - self.last[0], odom[1] - self.last[1]
            dth = (odom[2] - self.last[2] + 180.0) % 360.0 - 180.0
            dist = math.hypot(dx, dy)
            self.error += rng.normal(0.0, self.slip, 3) * np.array([dist, dist, abs(dth)])
        self.last = odom
        return (odom[0] + self.error[0], odom[1] + self.error[1], odom[2] + self.error[2])
