"""Packard & McGaugh (1996): a lesion on probe trials only (model.probe_lesion), probes
scored as place or response, configs/packard.toml. Kinematic, no rendering."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tamwg_mj.cli import main
from tamwg_mj.config.run import load_run_config, run_config_from
from tamwg_mj.config.loader import read_toml
from tamwg_mj.maze import plus_maze
from tamwg_mj.model.motivation import MotivationalS
from tamwg_mj.model.params import ModelParams
from tamwg_mj.runner.experiment import run_experiment
from tamwg_mj.runner.plan import trained_way
from tamwg_mj.runner.strategy import TrainedWay, probe_strategy
from tamwg_mj.sweep.names import STRATEGY_STEM
from tamwg_mj.sweep.strategies import aggregate_strategies, seed_strategies
from tamwg_mj.sweep.strategy_figure import group_label, strategy_figure

ROOT = Path(__file__).resolve().parent.parent
PACKARD = ROOT / "configs" / "packard.toml"


def _fields(lesion: str, probe_lesion: str, on_probe: bool):
    p = ModelParams()
    m = MotivationalS(p.action, p.tam, p.wg, 4.0, np.random.default_rng(0), lesion,
                      probe_lesion)
    m.on_probe = on_probe
    weights, expect = np.full(8, 0.7), np.full(8, 0.9)
    return m(turns=[90, -90], heading_index=2, tam_weights=weights, wg_expectations=expect,
             food_bearing=None, hunger_level=1.0)


@pytest.mark.parametrize("probe_lesion, cut", [("wg", "re_wg"), ("tam", "re_tam")])
def test_the_probe_lesion_cuts_its_term_on_probes_only(probe_lesion, cut):
    kept = "re_tam" if cut == "re_wg" else "re_wg"
    training = _fields("none", probe_lesion, on_probe=False)
    probe = _fields("none", probe_lesion, on_probe=True)
    intact = _fields("none", "none", on_probe=True)
    assert getattr(training, cut).max() > 0 and not getattr(probe, cut).any()
    np.testing.assert_array_equal(getattr(probe, kept), getattr(intact, kept))
    np.testing.assert_array_equal(training.total, intact.total)   # the same draws
    # model.lesion still cuts on every trial
    assert not _fields("wg", "none", on_probe=False).re_wg.any()


def _short(probe_lesion: str) -> object:
    """configs/packard.toml with 6 training trials, probes at 3 and 6."""
    data = read_toml(PACKARD)
    data["phase"][0]["trials"] = 2
    data["phase"][1].update(trials=6, probes=[3, 6])
    return run_config_from(data, {"world": "kinematic", "seed": 0},
                           {"model.probe_lesion": probe_lesion})


def test_a_short_packard_run_cuts_only_on_probes_and_scores_them(tmp_path):
    cfg = _short("tam")
    cuts: dict[int, set] = {}
    records = []

    def step(sensed, decision, agent):
        cuts.setdefault(len(records), set()).update(agent.MotivationalS.cuts)
        if agent.MotivationalS.cuts:
            assert not np.any(decision.diagnostics["RE_TAM"])

    run_experiment(cfg, tmp_path / "run", on_trial=records.append, on_step=step)
    for i, rec in enumerate(records):
        assert cuts[i] == ({"tam"} if rec.probe else set()), rec
        if rec.probe:
            assert (rec.maze, rec.start) == ("probe", "north")
            assert rec.strategy in ("place", "response", "other")
        else:
            assert rec.strategy == "" and rec.maze == "main" and rec.choice != "north"
    assert [r.phase_trial for r in records if r.probe] == [3, 6]


def test_the_config_is_packards_protocol():
    cfg = load_run_config(PACKARD)
    hab, training = cfg.phase
    assert (training.trials, training.probes, training.food) == (58, (29, 58), "west")
    assert (training.probe_maze, training.probe_start, training.probe_food) == \
        ("probe", "north", "none")
    assert "north" not in cfg.maze.layout_maze.arms             # training: a T
    assert "south" not in cfg.mazes["probe"].layout_maze.arms   # probes: the other T
    assert trained_way(cfg, training) == TrainedWay((-1.5, 1.75), -90, 0.5)


def test_place_response_scoring_on_constructed_probes():
    trained = TrainedWay((-1.5, 1.75), -90, 0.5)          # south start, food west: turn left
    plus = plus_maze(0.5, 1.5)
    assert probe_strategy(trained, plus, "west", 90) == "place"      # from the north
    assert probe_strategy(trained, plus, "east", -90) == "response"  # the trained left turn
    assert probe_strategy(trained, plus, "south", 0) == "other"
    assert probe_strategy(trained, plus, "none", None) == "other"
    assert probe_strategy(trained, plus, "west", -90) == "both"      # from the trained start
    assert probe_strategy(None, plus, "west", 90) == ""
    trials = [{"phase": "training", "phase_trial": 3, "probe": False, "strategy": ""}]
    seeds = [seed_strategies(trials + [
        {"phase": "training", "phase_trial": 29, "probe": True, "strategy": a},
        {"phase": "training", "phase_trial": 58, "probe": True, "strategy": b}])
        for a, b in (("place", "response"), ("place", "place"), ("other", "response"))]
    probes = aggregate_strategies(seeds + [{}])["training"]["probes"]
    day8, day16 = probes
    assert (day8["phase_trial"], day8["n"], day8["by_seed"]) == \
        (29, 3, ["place", "place", "other", None])
    assert day8["place"]["count"] == 2 and day8["place"]["mean"] == pytest.approx(2 / 3)
    lo, hi = day16["response"]["ci95"]
    assert day16["response"]["mean"] == pytest.approx(2 / 3) and 0.2 < lo < 2 / 3 < hi < 1


@pytest.mark.parametrize("setting, key", [
    ("model.probe_lesion=hippocampus", "model.probe_lesion"),
    ("model.probe_lesion=[1]", "model.probe_lesion"),
])
def test_bad_probe_lesions_are_one_line(capsys, tmp_path, setting, key):
    rc = main(["sweep", "--seeds", "0", "--world", "kinematic", "--config", str(PACKARD),
               "--set", setting, "--out", str(tmp_path / "s")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and key in err and "\n" not in err, err


@pytest.mark.parametrize("closed, problem", [('["up"]', "no arm of the plus maze"),
                                             ('["north", "south"]', "at most one"),
                                             ('["west", "west"]', "names an arm twice")])
def test_bad_closed_arms_are_one_line(capsys, write_toml, closed, problem):
    cfg = write_toml(f'[maze]\npreset = "plus"\nclosed_arms = {closed}\n')
    rc = main(["run", "--config", str(cfg), "--world", "kinematic", "--out", "/nonexistent"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and "closed_arms" in err and problem in err and "\n" not in err, err


def test_closed_arms_is_the_plus_mazes_key(capsys, write_toml):
    cfg = write_toml('[maze]\npreset = "t"\nclosed_arms = ["north"]\n')
    assert main(["run", "--config", str(cfg), "--out", "/nonexistent"]) == 2
    assert "applies to preset plus only" in capsys.readouterr().err


def test_a_plus_maze_without_its_south_arm_starts_north():
    maze = plus_maze(0.5, 1.5, ("south",))
    assert maze.start == "north" and set(maze.arms) == {"north", "east", "west"}


def test_the_strategy_figure_draws_the_groups_side_by_side(tmp_path):
    seeds = [seed_strategies([{"phase": "training", "phase_trial": k, "probe": True,
                               "strategy": st} for k, st in ((29, a), (58, b))])
             for a, b in (("place", "response"), ("place", "other"))]
    strategies = aggregate_strategies(seeds)
    groups = [(group_label({"model.probe_lesion": v}), strategies) for v in ("none", "wg")]
    assert [g for g, _ in groups] == ["intact", "WG cut\nat probes"]
    assert group_label({"model.action.noise_tam": 0.5}) == "noise_tam=0.5"
    paths = strategy_figure(groups, tmp_path / STRATEGY_STEM, "kinematic")
    assert [p.name for p in paths] == ["strategies.png", "strategies.pdf"]
    assert all(p.stat().st_size > 1000 for p in paths)
