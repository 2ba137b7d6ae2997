"""A ``dm_env.Environment`` of the robot in the config's maze and protocol.

Spaces
    Observation: a dict of arrays (envs/core.py lists them): camera images ``cam_*`` (uint8,
    H x W x 3), ``ranges`` (float64, one per ray, -1 = no hit), ``odometry`` (float64 x, y,
    heading deg), ``percept/*`` (float64, envs/percept_codec.py), ``food_eaten`` (float64, 0/1).
    Action: by ``action`` mode (envs/actions.py): ``{"direction": DiscreteArray(8), "step_m":
    BoundedArray(0, max)}`` (default), ``DiscreteArray(8)``, or ``BoundedArray([heading_deg,
    step_m])`` float32.
Rewards
    ``food``: 1.0 at the step the rat eats, ``water``: 1.0 at the step it drinks (a config with
    water; ``reward_terms`` holds the terms of the last step; they add up to the reward).
Episodes
    One trial of the protocol; LAST with discount 0 when the rat eats or stands in a dead end,
    LAST with discount 1 at a limit (a truncation). ``seed`` makes everything reproducible.
Version history
    v0: first version.
"""

from __future__ import annotations

from typing import Any

import dm_env
import numpy as np
from dm_env import specs

from tamwg_mj.config.run import RunConfig
from tamwg_mj.envs import percept_codec
from tamwg_mj.envs.core import TrialEnvCore
from tamwg_mj.runner.trial import TrialRecord


class TamWgDmEnv(dm_env.Environment):
    """The trial environment as dm_env (seeded from the config, or ``seed``)."""

    def __init__(self, cfg: RunConfig, *, observations: tuple[str, ...] | None = None,
                 action: str = "direction_step", seed: int | None = None) -> None:
        self.core = TrialEnvCore(cfg, observations=observations, action=action)
        if seed is not None:
            self.core.seed(seed)
        self._needs_reset = True

    def reset(self) -> dm_env.TimeStep:
        self._needs_reset = False
        obs = self.core.reset()
        if self.core.over:          # a degenerate trial: over before the first action
            self._needs_reset = True
        return dm_env.restart(obs)

    def step(self, action: Any) -> dm_env.TimeStep:
        if self._needs_reset:
            return self.reset()
        obs, reward, terminated, truncated = self.core.step(action)
        if terminated:
            self._needs_reset = True
            return dm_env.termination(reward, obs)
        if truncated:
            self._needs_reset = True
            return dm_env.truncation(reward, obs)
        return dm_env.transition(reward, obs)

    @property
    def last_record(self) -> TrialRecord | None:
        """The record of the episode that just ended (as a line of trials.jsonl)."""
        return self.core.last_record

    @property
    def reward_terms(self) -> dict[str, float]:
        return dict(self.core.reward_terms)

    def observation_spec(self) -> dict[str, specs.Array]:
        core = self.core
        out: dict[str, specs.Array] = {}
        if "images" in core.observations:
            for name, h, w in core.cameras:
                out[name] = specs.BoundedArray((h, w, 3), np.uint8, 0, 255, name=name)
        if "ranges" in core.observations:
            n = len(core.range_angles_deg)
            out["ranges"] = specs.BoundedArray((n,), np.float64, -1.0, np.inf, name="ranges")
        if "odometry" in core.observations:
            out["odometry"] = specs.Array((3,), np.float64, name="odometry")
        if "percept" in core.observations:
            for key, (lo, hi) in percept_codec.bounds(len(core.landmark_names)).items():
                out[key] = specs.BoundedArray(lo.shape, np.float64, lo, hi, name=key)
        out["food_eaten"] = specs.BoundedArray((), np.float64, 0.0, 1.0, name="food_eaten")
        return out

    def action_spec(self) -> Any:
        mode, top = self.core.action_mode, self.core.max_step_m
        if mode == "direction":
            return specs.DiscreteArray(8, dtype=np.int64, name="direction")
        if mode == "direction_step":
            return {"direction": specs.DiscreteArray(8, dtype=np.int64, name="direction"),
                    "step_m": specs.BoundedArray((), np.float64, 0.0, top, name="step_m")}
        return specs.BoundedArray((2,), np.float32, [-180.0, 0.0], [180.0, top],
                                  name="heading_step")

    def reward_spec(self) -> specs.Array:
        return specs.Array((), np.float64, name="reward")

    def close(self) -> None:
        self.core.close()
