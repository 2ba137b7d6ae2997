"""Gymnasium environments over the same core as the dm_env one (the ``gym`` extra).

``import tamwg_mj.envs.gym`` registers one id per shipped config (envs/registry.py):
``tamwg/TMaze-v0``, ``tamwg/PlusMaze-v0``, ... ``gymnasium.make("tamwg/TMaze-v0",
world="kinematic", observations=("percept", "odometry"))``.

Spaces
    Observation: ``Dict`` of ``Box`` (envs/core.py): ``cam_*`` uint8 H x W x 3, ``ranges``
    [-1, inf) m, ``odometry`` (x, y, heading deg), ``percept/*`` float64 (percept_codec.py),
    ``food_eaten`` {0, 1}.
    Action (``action=``): ``Dict(direction=Discrete(8), step_m=Box(0, max))`` (default),
    ``Discrete(8)`` (the model's step length), or ``Box([heading_deg, step_m])`` float32.
Rewards
    ``info["reward_food"]``: 1.0 when the rat eats; ``info["reward_water"]``: 1.0 when it
    drinks (a config with water); the reward is the sum of the terms.
Episodes
    One trial of the protocol. ``terminated`` when the rat eats or stands in a dead end,
    ``truncated`` at a limit (decisions, time, physics steps). ``reset(seed=...)`` starts
    the protocol over with that seed; ``reset(options={"start": PLACE, "food": ARM})`` runs
    the next trial from another start and/or with the food elsewhere ("none": no food), as a
    probe does. ``info["trial"]`` says which trial of the protocol it is, and at the end
    ``info["record"]`` holds the trial's line of trials.jsonl.
Version history
    v0: first version; the ``water`` reward term (0 without water) added with hunger and thirst.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from tamwg_mj.config.run import RunConfig
from tamwg_mj.envs import percept_codec
from tamwg_mj.envs.core import TrialEnvCore
from tamwg_mj.envs.registry import ENVIRONMENTS, make_config


class TamWgGymEnv(gymnasium.Env):
    """The trial environment as a Gymnasium Env."""

    metadata = {"render_modes": []}

    def __init__(self, name: str = "TMaze", *, cfg: RunConfig | None = None,
                 world: str | None = None, observations: tuple[str, ...] | None = None,
                 action: str = "direction_step", render_mode: str | None = None) -> None:
        settings = {"world": world} if world is not None else None
        cfg = make_config(name, settings) if cfg is None else cfg
        self.core = TrialEnvCore(cfg, observations=observations, action=action)
        self.render_mode = render_mode
        self.observation_space = _observation_space(self.core)
        self.action_space = _action_space(self.core)

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[dict, dict]:
        super().reset(seed=seed)
        if seed is not None:
            self.core.seed(seed)
        opts = dict(options or {})
        unknown = set(opts) - {"start", "food"}
        if unknown:
            raise ValueError(f"reset options {sorted(unknown)} unknown: use start, food")
        obs = self.core.reset(start=opts.get("start"), food=opts.get("food"))
        return obs, self._info()

    def step(self, action: Any) -> tuple[dict, float, bool, bool, dict]:
        obs, reward, terminated, truncated = self.core.step(action)
        return obs, reward, terminated, truncated, self._info()

    def _info(self) -> dict[str, Any]:
        core, nxt = self.core, self.core.next
        info: dict[str, Any] = {f"reward_{k}": v for k, v in core.reward_terms.items()}
        if nxt is not None:
            info.update(phase=nxt.phase.name, trial=nxt.trial, phase_trial=nxt.phase_trial,
                        probe=nxt.plan.probe, maze=nxt.plan.maze_name)
        if core.last_record is not None:
            info["record"] = dataclasses.asdict(core.last_record)
        return info

    def close(self) -> None:
        self.core.close()


def _observation_space(core: TrialEnvCore) -> spaces.Dict:
    out: dict[str, spaces.Space] = {}
    if "images" in core.observations:
        for name, h, w in core.cameras:
            out[name] = spaces.Box(0, 255, (h, w, 3), np.uint8)
    if "ranges" in core.observations:
        out["ranges"] = spaces.Box(-1.0, np.inf, (len(core.range_angles_deg),), np.float64)
    if "odometry" in core.observations:
        out["odometry"] = spaces.Box(-np.inf, np.inf, (3,), np.float64)
    if "percept" in core.observations:
        for key, (lo, hi) in percept_codec.bounds(len(core.landmark_names)).items():
            out[key] = spaces.Box(lo, hi, lo.shape, np.float64)
    out["food_eaten"] = spaces.Box(0.0, 1.0, (), np.float64)
    return spaces.Dict(out)


def _action_space(core: TrialEnvCore) -> spaces.Space:
    top = core.max_step_m
    if core.action_mode == "direction":
        return spaces.Discrete(8)
    if core.action_mode == "direction_step":
        return spaces.Dict({"direction": spaces.Discrete(8),
                            "step_m": spaces.Box(0.0, top, (), np.float64)})
    return spaces.Box(np.array([-180.0, 0.0], np.float32), np.array([180.0, top], np.float32),
                      dtype=np.float32)


def env_ids() -> list[str]:
    return [f"tamwg/{name}-v0" for name in ENVIRONMENTS]


def register_envs() -> None:
    """Register every named environment with Gymnasium (idempotent)."""
    for name, env_id in zip(ENVIRONMENTS, env_ids()):
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point="tamwg_mj.envs.gym:TamWgGymEnv",
                               kwargs={"name": name})


register_envs()
