"""The environments' core: one episode is one trial of the config's protocol, for any agent.

Both the dm_env and the Gymnasium environments wrap this. An episode is the trial ``tamwg
run`` would run next (the same phases, starts, food, probes and mazes: runner/protocol.py),
run by the same rules (runner/episode.py); after the protocol's last trial it starts again.
The agent is the caller's: the core holds no model.

Observations (``observations=``, any of):
- ``"images"``: the three camera images (``cam_left``, ``cam_front``, ``cam_right``: H x W x 3
  uint8 RGB), the physics world only;
- ``"ranges"``: the range fan (m, sorted by bearing, ``range_angles_deg``; -1 = no hit);
- ``"odometry"``: the robot's own pose estimate ``[x m, y m, heading deg]``;
- ``"percept"``: the model's percept as arrays (``percept/*``, envs/percept_codec.py).
``food_eaten`` (1.0 when the rat ate at this step) is always there: the rat knows it ate.
Nothing is rendered unless ``images`` or (on the physics robot) ``percept`` is observed.

Reward: 1.0 for the food eaten at this step, and 1.0 for the water drunk (a config with water),
else 0 (``reward_terms``). The drives are not observed, so a policy here cannot tell a hungry
rat from a thirsty one. An episode terminates when the rat eats or stands in a dead end after a move (the task's ends), and is truncated at a
limit (decisions, simulated or wall time, physics steps, instability).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from tamwg_mj.config.mazeset import MAIN
from tamwg_mj.config.run import RunConfig
from tamwg_mj.errors import TrialStopped, UserError
from tamwg_mj.envs import percept_codec
from tamwg_mj.envs.actions import check_mode, max_step, to_decision
from tamwg_mj.maze.rays import ray_distances
from tamwg_mj.runner.episode import TrialEpisode
from tamwg_mj.runner.experiment import MazeWorlds
from tamwg_mj.runner.protocol import NextTrial, Protocol
from tamwg_mj.runner.trial import TrialRecord, trial_record
from tamwg_mj.sim.cameras import camera_infos, range_ray_bearings_deg
from tamwg_mj.worlds.base import Sensed
from tamwg_mj.worlds.kinematic import Memo

OBSERVATIONS = ("images", "ranges", "odometry", "percept")
FOOD_REWARD = 1.0


def default_observations(cfg: RunConfig) -> tuple[str, ...]:
    """The robot's own senses: cameras (physics only), range fan and odometry."""
    return ("images", "ranges", "odometry") if cfg.world == "physics" else ("ranges", "odometry")


class TrialEnvCore:
    """Episodes of ``cfg``'s protocol, stepped by actions of ``action`` mode."""

    def __init__(self, cfg: RunConfig, *, observations: tuple[str, ...] | None = None,
                 action: str = "direction_step") -> None:
        obs = default_observations(cfg) if observations is None else tuple(observations)
        unknown = [o for o in obs if o not in OBSERVATIONS]
        if unknown or not obs:
            raise UserError(f"observations {unknown or '()'} unknown: choose from "
                            f"{', '.join(OBSERVATIONS)}")
        if "images" in obs and cfg.world != "physics":
            raise UserError("the kinematic world has no cameras: observe ranges, odometry or "
                            "percept, or use world = \"physics\"")
        self.observations = obs
        self.action_mode = check_mode(action)
        # Render only for what is observed: the percept's landmarks and food need the cameras.
        cameras = "images" in obs or "percept" in obs
        if cfg.world == "physics" and cameras != cfg.perception.cameras:
            cfg = dataclasses.replace(cfg, perception=dataclasses.replace(
                cfg.perception, cameras=cameras))
        self.base_cfg = cfg
        self.landmark_names = tuple(p.colour for p in cfg.maze.posts)
        self.cameras = tuple((c.name, c.height, c.width) for c in camera_infos(cfg.robot))
        self.range_angles_deg = np.sort(range_ray_bearings_deg(cfg.robot))
        self.max_step_m = max_step(cfg.model.action)
        self.cfg = cfg
        self.worlds: MazeWorlds | None = None
        self.protocol = Protocol(cfg)
        self.episode: TrialEpisode | None = None
        self.next: NextTrial | None = None
        self.sensed: Sensed | None = None
        self.last_record: TrialRecord | None = None
        self.reward_terms: dict[str, float] = {"food": 0.0, "water": 0.0}
        self._fans = Memo()

    # --- episodes ---------------------------------------------------------------------------
    def seed(self, seed: int) -> None:
        """Start over with ``seed``: the protocol from its first trial, new worlds."""
        self.cfg = dataclasses.replace(self.base_cfg, seed=int(seed))
        self.close()
        self.protocol = Protocol(self.cfg)

    def reset(self, start: str | None = None, food: str | None = None) -> dict[str, np.ndarray]:
        """Start the protocol's next trial, from place ``start`` and with food at end place
        ``food`` ("none": no food) where given (a probe of the caller's); its first
        observation. A trial cut short by a reset does not count: it runs again."""
        if self.worlds is None:
            self.worlds = MazeWorlds(self.cfg)
        if self.protocol.finished:
            self.protocol = Protocol(self.cfg)
        nxt = self.protocol.next_trial()
        plan, phase = nxt.plan, nxt.phase
        places = plan.maze.layout_maze.place_names
        if start is not None:
            if start not in places:
                raise UserError(f"start {start!r} is no place of the maze: use one of "
                                f"{', '.join(places)}")
            plan = dataclasses.replace(plan, start=start)
        if food is not None:
            ends = tuple(p.name for p in plan.maze.layout_maze.ends)
            if food != "none" and food not in ends:
                raise UserError(f"food {food!r} is no end place of the maze: use one of "
                                f"{', '.join(ends)} or none")
            phase = dataclasses.replace(phase, **{"probe_food" if plan.probe else "food": food})
        self.next = dataclasses.replace(nxt, plan=plan, phase=phase)
        self.episode = TrialEpisode(self.worlds.get(plan), plan.maze, phase,
                                    self.cfg.trial, trial=nxt.trial, start=plan.start,
                                    probe=plan.probe, maze_name=plan.maze_name,
                                    trained=plan.trained)
        self.last_record = None
        self.reward_terms = {"food": 0.0, "water": 0.0}
        try:
            self.sensed = self.episode.begin()
            self.episode.conclude()
        except TrialStopped as stop:
            self.episode.stopped(stop)
        if self.episode.over:
            self._finish()
        return self.observe()

    def step(self, action: object) -> tuple[dict[str, np.ndarray], float, bool, bool]:
        """Carry out ``action``: (observation, reward, terminated, truncated)."""
        ep = self.episode
        if ep is None:
            raise RuntimeError("reset() the environment before stepping it")
        acted = not ep.over         # a step after the end repeats the end, with no reward
        if acted:
            sensed = self.sensed
            assert sensed is not None
            decision = to_decision(self.action_mode, action, sensed.percept,
                                   sensed.odometry[2], self.cfg.model.action)
            try:
                self.sensed = ep.act(decision)
                ep.conclude()
            except TrialStopped as stop:
                ep.stopped(stop)
            if ep.over:
                self._finish()
        assert self.sensed is not None
        # One term per resource: eating, and drinking (a thirsty rat's protocol).
        self.reward_terms = {"food": FOOD_REWARD if acted and self.sensed.food_eaten else 0.0,
                             "water": FOOD_REWARD if acted and self.sensed.water_drunk else 0.0}
        reward = sum(self.reward_terms.values())
        return self.observe(), reward, ep.terminal, ep.over and not ep.terminal

    def _finish(self) -> None:
        ep, nxt = self.episode, self.next
        assert ep is not None and nxt is not None
        self.last_record = trial_record(ep, None, nxt.phase_trial)   # type: ignore[arg-type]
        self.protocol.done(self.last_record, 0)

    @property
    def over(self) -> bool:
        return self.episode is not None and self.episode.over

    # --- observations -----------------------------------------------------------------------
    def observe(self) -> dict[str, np.ndarray]:
        sensed = self.sensed
        assert sensed is not None
        out: dict[str, np.ndarray] = {}
        if "images" in self.observations:
            images = sensed.images or {}
            for name, h, w in self.cameras:
                img = images.get(name)
                out[name] = np.zeros((h, w, 3), np.uint8) if img is None else \
                    np.ascontiguousarray(img, dtype=np.uint8)
        if "ranges" in self.observations:
            out["ranges"] = self._ranges(sensed)
        if "odometry" in self.observations:
            out["odometry"] = np.array(sensed.odometry, dtype=float)
        if "percept" in self.observations:
            out.update(percept_codec.encode(sensed.percept, self.landmark_names))
        out["food_eaten"] = np.array(1.0 if sensed.food_eaten else 0.0)
        return out

    def _ranges(self, sensed: Sensed) -> np.ndarray:
        if sensed.ranges is not None:
            return np.array(sensed.ranges, dtype=float)
        # The kinematic world has no sensors: the fan is the exact distance to the walls
        # (memoised per maze and pose, as the world memoises its percepts).
        ep = self.episode
        assert ep is not None
        x, y, heading = sensed.true_pose

        def fan() -> np.ndarray:
            theta = np.radians(heading + self.range_angles_deg)
            d = np.asarray(ray_distances(ep.layout.walls, x, y, theta), dtype=float)
            return np.where(np.isfinite(d), d, -1.0)        # as a rangefinder's 'no hit'
        return self._fans.get((self.maze_name, x, y, heading), fan).copy()


    @property
    def maze_name(self) -> str:
        return self.next.plan.maze_name if self.next is not None else MAIN

    def close(self) -> None:
        if self.worlds is not None:
            self.worlds.close()
            self.worlds = None

