"""Hunger and thirst (Hirsh 1978): the config, the thirst drive's learning, water in both
worlds, and the behaviour: the intact rat runs to what it lacks, TAM alone cannot tell."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pytest

from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.config.run import load_run_config
from tamwg_mj.errors import ConfigError
from tamwg_mj.model.agent import FoodSignal, TamWgAgent
from tamwg_mj.model.params import ModelParams, WGParams
from tamwg_mj.model.world_graph import WorldGraphL
from tamwg_mj.worlds.kinematic import KinematicWorld

ROOT = Path(__file__).resolve().parent.parent
THIRSTY = '[model]\ndrives = ["hunger", "thirst"]\n'
PHASE = '[[phase]]\nname = "p"\ntrials = 2\nfood = "left"\n'


@pytest.mark.parametrize("text,needle", [
    (PHASE + 'water = "right"\n', 'set model.drives = \\["hunger", "thirst"\\]'),
    (PHASE + 'drive = "thirst"\n', "needs a thirsty rat"),
    (THIRSTY + PHASE + 'water = "left"\n', "where the food is"),
    (THIRSTY + PHASE + 'water = "middle"\n', "unknown place 'middle'"),
    (THIRSTY + PHASE + 'drive = "sleep"\n', "drive"),
    (THIRSTY + PHASE + 'deprived = 1.5\n', "deprived"),
    ('[model]\ndrives = ["thirst"]\n' + PHASE, "drives"),
    (THIRSTY + '[[maze.posts]]\nname = "c"\nx = 1.9\ny = 3.4\ncolour = "cyan"\n' + PHASE,
     "post 'c' is cyan"),
])
def test_bad_drive_configs_name_the_key_and_the_fix(write_toml, text, needle):
    with pytest.raises(ConfigError, match=needle):
        load_run_config(write_toml(text))


def test_deprivation_sets_the_drives_before_a_trial():
    params = ModelParams(drives=("hunger", "thirst"))
    agent = TamWgAgent(params, ("red",), (-1.0, 1.0, -1.0, 1.0), 0)
    agent.reset_trial((0.0, 0.0), {"thirst": 0.9, "hunger": 0.1})
    assert agent.Thirst.hunger == pytest.approx(0.9) and agent.Drive.hunger == pytest.approx(0.1)
    plain = TamWgAgent(ModelParams(), ("red",), (-1.0, 1.0, -1.0, 1.0), 0)
    with pytest.raises(ValueError, match="no thirst drive"):
        plain.reset_trial((0.0, 0.0), {"thirst": 0.9})


def _pat(idx, n=400):
    x = np.zeros(n)
    x[list(idx)] = 1.0
    return x


def test_the_world_graph_learns_an_expectation_per_drive():
    """Water found going east teaches thirst's actor only; the drives' levels weigh them."""
    wg = WorldGraphL(WGParams(), 400, ("thirst",))
    a, b = _pat(range(0, 100)), _pat(range(200, 300))
    wg.update(a, 2, True, (0.0, 0.0))
    wg.mark(0, a)                                    # leave node 0 going east
    wg.update(b, 0, True, (0.5, 0.0))
    wg.reinforce(-0.05, b, {"thirst": 1.0})          # no food, but water
    node = wg.nodes[0]
    assert node.weights[0] < 0 < node.drive_weights["thirst"][0]
    wg.reset_trial()
    wg.update(a, 2, True, (0.0, 0.0))
    thirsty = wg.expectations(a, {"hunger": 0.1, "thirst": 1.0})
    hungry = wg.expectations(a, {"hunger": 1.0, "thirst": 0.1})
    assert thirsty[0] > 0.03 and hungry[0] < 0.01          # 0.04 x 1 + ..., 0.04 x 0.1 - ...
    assert np.array_equal(wg.expectations(a), wg.expectations(a, None))


def test_drinking_reinforces_thirst_by_its_level():
    params = ModelParams(drives=("hunger", "thirst"))
    agent = TamWgAgent(params, ("red",), (-1.0, 1.0, -1.0, 1.0), 0)
    world = KinematicWorld(MazeConfig(), 0.2)
    maze = MazeConfig()
    world.start_trial(food_xy=None, start_pose=maze.start_pose, water_xy=maze.food_xy("left"))
    agent.reset_trial(maze.start_pose[:2], {"hunger": 0.2, "thirst": 0.8})
    d = agent.step(world.sense().percept, maze.start_pose, FoodSignal(drank=True))
    assert d.diagnostics["thirst"] < 0.8                 # drinking reduced thirst
    # TAM learns from the water as it would from food: R+ x thirst level + rv.
    assert d.diagnostics["reinforcement"] == pytest.approx(0.8 + 0.8 * 0.2)


def test_the_kinematic_world_puts_and_gives_water():
    maze = MazeConfig()
    world = KinematicWorld(maze, 0.2)
    jx, jy = 0.0, 2.25
    world.start_trial(food_xy=maze.food_xy("left"), start_pose=(jx, jy, 90.0),
                      water_xy=maze.food_xy("right"))
    seen = world.sense()
    assert seen.percept.water is not None and abs(seen.percept.water.bearing_deg + 90) < 5.0
    assert seen.percept.food is not None and abs(seen.percept.food.bearing_deg - 90) < 5.0
    wx, wy = maze.food_xy("right")
    world.start_trial(food_xy=None, start_pose=(wx - 0.1, wy, 0.0), water_xy=(wx, wy))
    assert world.sense().water_drunk and world.water is None
    blind = KinematicWorld(maze, 0.2, look_for_food=False)
    blind.start_trial(food_xy=maze.food_xy("left"), start_pose=(jx, jy, 90.0),
                      water_xy=maze.food_xy("right"))
    assert blind.sense().percept.water is None and blind.sense().percept.food is None


def _last_sessions_rate(seed: int, lesion: str) -> float:
    from tamwg_mj.runner.experiment import run_experiment

    cfg = load_run_config(ROOT / "configs" / "hirsh.toml", {"world": "kinematic", "seed": seed},
                          {"model.lesion": lesion})
    records = []
    with tempfile.TemporaryDirectory() as d:
        run_experiment(cfg, Path(d) / "r", on_trial=records.append)
    sessions = [p.name for p in cfg.phase if p.drive]
    last = sessions[-4:]                               # the last 2 of each drive
    scored = [r for r in records if r.phase in last]
    goal = {p.name: p.goal for p in cfg.phase}
    return sum(r.choice == goal[r.phase] for r in scored) / len(scored)


@pytest.mark.slow
def test_the_intact_rat_runs_to_what_it_lacks_and_tam_alone_cannot_tell():
    """Measured on seeds 0-3: intact 1.00 on every seed; WG lesioned 0.46-0.58."""
    for seed in (0, 1):
        assert _last_sessions_rate(seed, "none") >= 0.9
        assert _last_sessions_rate(seed, "wg") <= 0.7


def test_each_drives_expectation_counts_by_its_level_over_the_strongest():
    """RE_WG = sum over drives of level / strongest level x that drive's expectation."""
    params = ModelParams(drives=("hunger", "thirst"))
    agent = TamWgAgent(params, ("red",), (-1.0, 1.0, -1.0, 1.0), 0)
    maze = MazeConfig()
    world = KinematicWorld(maze, 0.2)
    world.start_trial(food_xy=None, start_pose=maze.start_pose)
    agent.reset_trial(maze.start_pose[:2], {"hunger": 0.2, "thirst": 0.8})
    seen = []
    real = agent.WorldGraphL.expectations
    agent.WorldGraphL.expectations = lambda pcl, w=None: seen.append(w) or real(pcl, w)
    agent.step(world.sense().percept, maze.start_pose)
    assert seen[0] == pytest.approx({"hunger": 0.25, "thirst": 1.0}, rel=1e-3)


def test_water_in_sight_is_a_stimulus_as_strong_as_thirst():
    from tamwg_mj.model.motivation import MotivationalS
    from tamwg_mj.model.params import ActionParams, TAMParams

    m = MotivationalS(ActionParams(noise_tam=0.0, noise_wg=0.0), TAMParams(), WGParams(), 2.0,
                      np.random.default_rng(0))
    args = ([0, 90, -90], 2, np.zeros(8), np.zeros(8), None, 0.9)
    assert not m(*args).st.any()
    assert not m(*args, water_bearing=-90.0).st.any()          # thirst 0 by default
    st = m(*args, water_bearing=-90.0, thirst_level=0.5).st
    assert st.max() == pytest.approx(ActionParams().stimulus_gain * 0.5)


def test_merged_nodes_keep_each_drives_stronger_weights():
    wg = WorldGraphL(WGParams(), 400, ("thirst",))
    a = _pat(range(0, 100))
    wg.update(a, 2, True, (0.0, 0.0))
    wg.mark(0, a)
    wg.update(_pat(range(300, 400)), 0, True, (0.3, 0.4))
    wg.nodes[1].patterns[2] = a.copy()
    wg.nodes[0].drive_weights["thirst"][:] = [0.1, 0, 0, 0, 0, 0, 0, 0]
    wg.nodes[1].drive_weights["thirst"][:] = [0, 0.4, 0, 0, 0, 0, 0, 0.2]
    wg.reset_trial()
    assert wg.update(a, 2, True, (0.0, 0.0)) == 0 and wg.merges == 1
    assert list(wg.nodes[0].drive_weights["thirst"]) == [0.1, 0.4, 0, 0, 0, 0, 0, 0.2]


def test_a_thirsty_rat_saved_and_loaded_keeps_its_thirst_and_its_water_map(tmp_path):
    params = ModelParams(drives=("hunger", "thirst"))
    maze = MazeConfig()
    a = TamWgAgent(params, ("red", "blue", "yellow"), maze.layout_maze.bounds, 3)
    world = KinematicWorld(maze, 0.2)
    world.start_trial(food_xy=None, start_pose=maze.start_pose, water_xy=maze.food_xy("right"))
    a.reset_trial(maze.start_pose[:2], {"hunger": 0.1, "thirst": 0.9})
    for _ in range(6):
        d = a.step(world.sense().percept, world.pose)
        world.act(d)
    a.WorldGraphL.nodes[0].drive_weights["thirst"][3] = 0.25     # a learnt value to carry
    a.save(tmp_path / "m")
    b = TamWgAgent(params, ("red", "blue", "yellow"), maze.layout_maze.bounds, 99)
    b.load(tmp_path / "m")
    assert b.Thirst.hunger == a.Thirst.hunger
    assert b.WorldGraphL.nodes[0].drive_weights["thirst"][3] == 0.25
    assert np.array_equal(b.WorldGraphL.drive_critic["thirst"], a.WorldGraphL.drive_critic["thirst"])
    assert np.array_equal(b.WorldGraphL.drive_actor["thirst"], a.WorldGraphL.drive_actor["thirst"])
