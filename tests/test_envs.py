"""The environments: specs against real observations, Gymnasium's checker, the action modes,
rewards and episode ends, determinism, and TAM-WG as a policy making tamwg run's choices."""

from __future__ import annotations

import dataclasses
import json
import warnings

import numpy as np
import pytest

import tamwg_mj as tm
from tamwg_mj.envs import percept_codec
from tamwg_mj.envs.actions import auto_step, from_decision, to_decision
from tamwg_mj.envs.dm import TamWgDmEnv
from tamwg_mj.envs.policy import TamWgPolicy
from tamwg_mj.envs.registry import ENVIRONMENTS, make_config
from tamwg_mj.errors import UserError

PERCEPT = ("percept", "ranges", "odometry")
SHORT_PROTOCOL = """
[[phase]]
name = "habituation"
trials = 4
food = "none"
until_all_arms = true

[[phase]]
name = "training"
trials = 4
food = "left"
"""


def _episode(env: TamWgDmEnv, policy: TamWgPolicy, check=None) -> int:
    ts, steps = env.reset(), 0
    while True:
        if check is not None:
            check(ts)
        action = policy.step(ts)
        if ts.last():
            return steps
        ts = env.step(action)
        steps += 1


def _validate(env: TamWgDmEnv):
    spec = env.observation_spec()

    def check(ts):
        assert set(ts.observation) == set(spec)
        for key, s in spec.items():
            s.validate(ts.observation[key])
        if not ts.first():
            env.reward_spec().validate(np.asarray(ts.reward, dtype=np.float64))
    return check


@pytest.mark.parametrize("name", list(ENVIRONMENTS))
def test_dm_env_specs_hold_for_real_observations_of_every_named_maze(name):
    cfg = make_config(name, {"world": "kinematic", "seed": 1})
    env = TamWgDmEnv(cfg, observations=PERCEPT)
    policy = TamWgPolicy(cfg)
    for _ in range(3):
        _episode(env, policy, _validate(env))
    env.close()


@pytest.mark.render
@pytest.mark.parametrize("name", ["TMaze", "PlusMaze", "RadialMaze", "TextMaze"])
def test_dm_env_pixel_specs_hold_on_the_physics_robot(name):
    cfg = make_config(name, {"seed": 2})
    env = TamWgDmEnv(cfg, observations=("images", "ranges", "odometry", "percept"))
    check = _validate(env)
    ts = env.reset()
    check(ts)
    assert ts.observation["cam_front"].std() > 0          # a real image, not a blank
    ts = env.step({"direction": 2, "step_m": 0.2})       # north, along the start arm
    check(ts)
    env.close()


@pytest.mark.parametrize("name", list(ENVIRONMENTS))
def test_gymnasium_checker_passes_for_every_registered_id(name):
    gymnasium = pytest.importorskip("gymnasium")
    from gymnasium.utils.env_checker import check_env
    import tamwg_mj.envs.gym as tgym

    assert f"tamwg/{name}-v0" in tgym.env_ids()
    env = gymnasium.make(f"tamwg/{name}-v0", world="kinematic", observations=PERCEPT)
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # a warning of the checker is a failure here,
        # but for unbounded values: odometry drifts, and a clearance has no upper bound.
        warnings.filterwarnings("ignore", message=".*infinity. This is probably too")
        check_env(env.unwrapped)
    env.close()


@pytest.mark.render
def test_gymnasium_checker_passes_with_pixels_on_the_physics_robot():
    gymnasium = pytest.importorskip("gymnasium")
    from gymnasium.utils.env_checker import check_env
    import tamwg_mj.envs.gym  # noqa: F401

    env = gymnasium.make("tamwg/TMaze-v0", action="direction")
    check_env(env.unwrapped)
    env.close()


def _choices_both_ways(cfg, tmp_path) -> tuple[list[str], list[str]]:
    """The choices of TAM-WG's policy in the environment, and of ``tamwg run``'s run."""
    tm.run_protocol(cfg, tmp_path / "run")
    lines = (tmp_path / "run" / "trials.jsonl").read_text().splitlines()
    want = [json.loads(line)["choice"] for line in lines]
    env, policy = TamWgDmEnv(cfg, observations=("percept", "odometry")), TamWgPolicy(cfg)
    got = []
    for _ in want:
        _episode(env, policy)
        got.append(env.last_record.choice)
    return got, want


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_tamwg_policy_in_the_env_makes_the_choices_of_tamwg_run(seed, tmp_path):
    cfg = tm.load_config(settings={"world": "kinematic", "seed": seed})
    got, want = _choices_both_ways(cfg, tmp_path)
    assert got == want
    assert len(set(want)) > 1                   # the run made choices worth comparing


@pytest.mark.render
@pytest.mark.slow
def test_tamwg_policy_makes_the_choices_of_tamwg_run_on_the_physics_robot(tmp_path):
    cfg = tm.config_from_toml(SHORT_PROTOCOL, settings={"seed": 4})
    got, want = _choices_both_ways(cfg, tmp_path)
    assert got == want


def test_percept_round_trips_exactly_through_the_observation_arrays():
    cfg = make_config("TextMaze", {"world": "kinematic"})
    names = tuple(p.colour for p in cfg.maze.posts)
    with tm.Session(cfg) as session:
        for _ in range(40):
            p = session.step().sensed.percept
            back = percept_codec.decode(percept_codec.encode(p, names), names)
            assert sorted(back.landmarks, key=lambda s: s.name) == \
                sorted(p.landmarks, key=lambda s: s.name)
            assert back.food == p.food and back.openings_deg == p.openings_deg
            assert back.opening_clearance_m == p.opening_clearance_m
            assert back.forward_clearance_m == p.forward_clearance_m
            assert tuple(back.ahead) == tuple(p.ahead[:len(p.openings_deg)]) + \
                ((),) * (len(p.openings_deg) - len(p.ahead))


def test_direction_mode_steps_as_far_as_tamwg_does():
    """The ``direction`` action's step is the model's own displacement rule."""
    cfg = tm.load_config(settings={"world": "kinematic", "seed": 5})
    compared = 0
    with tm.Session(cfg) as session:
        for _ in range(120):
            step = session.step()
            d = step.decision
            if d.look_again or not step.activity.turns:
                continue
            k = round(d.heading_deg / 45) % 8
            assert auto_step(step.sensed.percept, step.sensed.odometry[2], k,
                             cfg.model.action) == pytest.approx(d.displacement_m, abs=1e-12)
            compared += 1
    assert compared > 50


def test_actions_convert_both_ways_and_malformed_ones_are_refused():
    params = tm.load_config().model.action
    from perception.percept import Percept
    p = Percept()
    d = to_decision("direction_step", {"direction": 3, "step_m": 0.4}, p, 0.0, params)
    assert (d.heading_deg, d.displacement_m) == (135.0, 0.4)
    assert from_decision("direction_step", d) == {"direction": 3, "step_m": 0.4}
    h = to_decision("heading", np.array([-100.0, 0.25], np.float32), p, 0.0, params)
    assert h.heading_deg == pytest.approx(-100.0) and h.displacement_m == pytest.approx(0.25)
    assert to_decision("direction", 2, p, 0.0, params).displacement_m == 0.0   # nothing open
    for mode, bad in [("direction_step", {"direction": 8, "step_m": 0.1}),
                      ("direction_step", {"direction": 1, "step_m": -0.1}),
                      ("direction_step", {"direction": 1, "step_m": 99.0}),
                      ("direction_step", [1, 0.1]), ("heading", [np.nan, 0.1]),
                      ("direction", -1)]:
        with pytest.raises(ValueError):
            to_decision(mode, bad, p, 0.0, params)


def _drive(env: TamWgDmEnv, actions):
    ts = env.reset()
    out = [ts]
    for a in actions:
        if ts.last():
            break
        ts = env.step(a)
        out.append(ts)
    return out


def test_food_terminates_with_its_reward_and_a_limit_truncates():
    cfg = tm.config_from_toml('[[phase]]\nname = "training"\ntrials = 3\nfood = "left"\n',
                              settings={"world": "kinematic"})
    env = TamWgDmEnv(cfg, observations=("odometry",), action="direction")
    # North up the base to the junction, then west along the left arm to the food.
    steps = _drive(env, [2] * 6 + [4] * 8)
    last = steps[-1]
    assert last.last() and last.discount == 0.0 and last.reward == 1.0
    assert env.reward_terms == {"food": 1.0, "water": 0.0} and sum(env.reward_terms.values()) == last.reward
    assert env.last_record.outcome == "food" and env.last_record.choice == "left"
    assert all(ts.reward == 0.0 for ts in steps[1:-1])
    _, again, terminated, _ = env.core.step(2)      # past the end: the end again, unpaid
    assert again == 0.0 and terminated
    short = dataclasses.replace(cfg, trial=dataclasses.replace(cfg.trial, max_decisions=3))
    env2 = TamWgDmEnv(short, observations=("odometry",), action="direction")
    steps = _drive(env2, [6] * 10)                 # south into the start's dead end and back
    assert steps[-1].last() and env2.last_record.outcome in ("timeout", "arm_end")
    if env2.last_record.outcome == "timeout":
        assert steps[-1].discount == 1.0           # truncated, not terminated


def test_gymnasium_keeps_terminated_and_truncated_apart():
    pytest.importorskip("gymnasium")
    from tamwg_mj.envs.gym import TamWgGymEnv

    cfg = tm.load_config(settings={"world": "kinematic", "trial.max_decisions": 2})
    env = TamWgGymEnv(cfg=cfg, observations=("odometry",), action="direction")
    env.reset(seed=3)
    _, reward, terminated, truncated, info = env.step(0)     # east: into the base's wall
    assert (terminated, truncated) == (False, True) and reward == 0.0
    assert info["record"]["outcome"] == "timeout" and info["reward_food"] == 0.0


def test_same_seed_same_observations_and_reset_options():
    pytest.importorskip("gymnasium")
    from tamwg_mj.envs.gym import TamWgGymEnv

    env = TamWgGymEnv("PlusMaze", world="kinematic", observations=PERCEPT, action="direction")
    runs = []
    for _ in range(2):
        obs, _ = env.reset(seed=11)
        seq = [obs]
        for a in 2, 2, 2, 4:
            obs, *_ = env.step(int(a))
            seq.append(obs)
        runs.append(seq)
    for a, b in zip(*runs):
        assert all(np.array_equal(a[k], b[k]) for k in a)
    obs, info = env.reset(options={"start": "east", "food": "none"})
    assert obs["odometry"][0] > 0.5                    # started at the east arm's end
    with pytest.raises(UserError, match="no place"):
        env.reset(options={"start": "attic"})


@pytest.mark.render
def test_no_rendering_when_no_observation_needs_images():
    cfg = tm.load_config(settings={"seed": 1})
    env = TamWgDmEnv(cfg, observations=("ranges", "odometry"), action="direction")
    ts = env.reset()
    ts = env.step(2)
    world = env.core.worlds.get(env.core.next.plan)
    assert world.world._renderers == {} and ts.observation["ranges"].max() > 0
    env.close()


def test_kinematic_observations_need_no_cameras():
    cfg = tm.load_config(settings={"world": "kinematic"})
    with pytest.raises(UserError, match="no cameras"):
        TamWgDmEnv(cfg, observations=("images",))
    with pytest.raises(UserError, match="unknown"):
        TamWgDmEnv(cfg, observations=("smell",))
    with pytest.raises(UserError, match="action mode"):
        TamWgDmEnv(cfg, action="teleport")


def test_env_bench_times_both_environments():
    from tamwg_mj.envs.bench import env_bench

    cfg = tm.config_from_toml(SHORT_PROTOCOL, settings={"world": "kinematic"})
    out = env_bench(cfg, 150)
    assert out["percept_kinematic"]["steps"] >= 150
    px = out["pixels"]
    assert px["world"] == "kinematic" and px["steps"] > 0 and px["episodes"] >= 5
    assert px["ms_per_step_with_tamwg"] >= px["ms_per_env_step"] > 0


def test_a_reset_mid_trial_runs_that_trial_again():
    cfg = tm.load_config(settings={"world": "kinematic"})
    env = TamWgDmEnv(cfg, observations=("odometry",), action="direction")
    first = env.reset()
    env.step(2)                                  # cut short: not counted
    again = env.reset()
    assert env.core.next.trial == 1
    assert np.array_equal(first.observation["odometry"], again.observation["odometry"])
