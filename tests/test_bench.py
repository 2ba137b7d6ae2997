"""tamwg bench: the figures it prints add up (stages to the wall time) and start-up is
timed apart from the run."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tamwg_mj.cli import main
from tamwg_mj.config.robot import RobotConfig
from protocols import short_protocol

SHORT = short_protocol(training=2)


def test_bench_prints_its_stages_start_up_and_rates(tmp_path, write_toml, capsys):
    cfg = write_toml(SHORT, "short.toml")
    assert main(["bench", "--world", "kinematic", "--config", str(cfg), "--quiet",
                 "--model-steps", "7"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["trials"] == 4 and out["decisions"] > 0
    assert "startup_s" in out and out["wall_time_s"] > 0   # start-up: ~0 once warm
    stages = out["stage_seconds"]
    assert {"model", "recording", "other"} <= set(stages)
    assert abs(sum(stages.values()) - out["wall_time_s"]) < 0.01
    assert abs(out["sim_s_per_wall_s"] / (out["sim_time_s"] / out["wall_time_s"]) - 1) < 0.01
    assert "floor" not in out                  # the floor is the physics world's


@pytest.mark.render
def test_the_physics_bench_prints_its_floor_and_each_stage_over_its_bare_part(
        tmp_path, write_toml, capsys):
    cfg = write_toml(short_protocol(training=1), "short.toml")
    assert main(["bench", "--config", str(cfg), "--quiet", "--model-steps", "7"]) == 0
    out = json.loads(capsys.readouterr().out)
    floor, stages = out["floor"], out["stage_seconds"]
    assert out["control_backend"] == "numba"
    assert floor["floor_s"] == pytest.approx(floor["physics_s"] + floor["render_s"], abs=2e-4)
    # One slice of the floor per trial; together they are the run's steps and decisions.
    assert floor["slices"] == out["trials"] > 1
    assert floor["render_sets"] == out["decisions"]
    timestep = RobotConfig().timestep
    assert floor["physics_steps"] == pytest.approx(out["sim_time_s"] / timestep, abs=3)
    assert len(floor["ratio_by_quarter"]) == min(4, out["trials"])
    assert min(floor["ratio_by_quarter"]) > 0
    # Each printed ratio is the unrounded quotient; recomputed from printed (4-decimal)
    # seconds it can differ by the rounding's propagation, plus the ratio's own rounding.
    for ratio, num, num_half_unit, den in (
            (floor["ratio_to_floor"], out["wall_time_s"], 5e-4, floor["floor_s"]),
            (floor["physics_stage_over_bare"], stages["physics"], 5e-5, floor["physics_s"]),
            (floor["render_stage_over_bare"], stages["render"], 5e-5, floor["render_s"])):
        assert den > 0
        slack = (num_half_unit + num / den * 5e-5) / den + 5e-4
        assert ratio == pytest.approx(num / den, abs=slack)
    # The slices' own time is not the run's: the stages still add up to its wall time.
    assert abs(sum(stages.values()) - out["wall_time_s"]) < 0.01


class _Meter:
    """A FloorMeter whose slices take scripted seconds (physics, render)."""

    def __init__(self, seconds):
        self.seconds = list(seconds)
        self.physics_s = self.render_s = 0.0
        self.steps = self.render_sets = 0

    def measure(self, sim_time_s, renders):
        physics, render = self.seconds.pop(0)
        self.physics_s += physics
        self.render_s += render
        self.render_sets += renders
        return physics, render


def _slices(parts, floors):
    """FloorSlices with its trials' run seconds and floor slices scripted."""
    from tamwg_mj.commands.bench_floor import FloorSlices

    slices = FloorSlices.__new__(FloorSlices)
    slices.meters, slices.cameras = {"main": _Meter(floors)}, True
    slices.spent_s, slices.parts, slices._mark = 0.0, [], None
    for run_s in parts:
        slices.trial(1.0, 1)
        slices.parts[-1] = (run_s, slices.parts[-1][1])
    return slices


def test_the_floor_is_the_sum_of_its_slices_and_its_quarters_are_said(capsys):
    steady = _slices([1.5] * 8, [(0.5, 0.5)] * 8).report(12.0, {"physics": 4.4, "render": 4.8})
    assert steady["floor_s"] == 8.0 and steady["ratio_to_floor"] == 1.5
    assert steady["ratio_by_quarter"] == [1.5] * 4
    assert steady["physics_stage_over_bare"] == 1.1 and steady["render_stage_over_bare"] == 1.2
    assert capsys.readouterr().err == ""
    # The last quarter's trials ran at twice the cost of the first's against the same floor.
    moved = _slices([1.0, 1.0, 1.5, 1.5, 1.5, 1.5, 2.0, 2.0], [(0.5, 0.5)] * 8)
    assert moved.report(12.0, {})["ratio_by_quarter"] == [1.0, 1.5, 1.5, 2.0]
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "moved from 1.00 to 2.00 between quarters" in err


def test_without_cameras_the_render_ratio_is_none():
    report = _slices([1.0] * 4, [(0.5, 0.0)] * 4).report(4.0, {"physics": 2.2, "render": 0.0})
    assert report["render_s"] == 0.0 and report["render_stage_over_bare"] is None
    assert report["ratio_to_floor"] == 2.0 and report["ratio_by_quarter"] == [2.0] * 4


@pytest.mark.render
def test_the_slices_time_is_kept_out_of_the_runs_time_and_its_checkpoint_clock(
        tmp_path, write_toml, capsys, monkeypatch):
    import time as clock

    import tamwg_mj.api
    from tamwg_mj.sim.floor import FloorMeter

    real_measure, real_run = FloorMeter.measure, tamwg_mj.api.run_protocol
    clocks = []

    def slow_measure(self, sim_time_s, renders):       # each slice 1 s longer
        clock.sleep(1.0)
        return real_measure(self, sim_time_s, renders)

    def run_protocol(cfg, out, **kw):
        clocks.append(kw["clock"])
        return real_run(cfg, out, **kw)

    monkeypatch.setattr(FloorMeter, "measure", slow_measure)
    monkeypatch.setattr(tamwg_mj.api, "run_protocol", run_protocol)
    cfg = write_toml(short_protocol(training=1), "short.toml")
    t0 = clock.perf_counter()
    assert main(["bench", "--config", str(cfg), "--quiet", "--model-steps", "7"]) == 0
    elapsed = clock.perf_counter() - t0
    out = json.loads(capsys.readouterr().out)
    slept = 1.0 * out["floor"]["slices"]
    assert out["wall_time_s"] < elapsed - slept                  # not in the run's time
    assert out["floor"]["floor_s"] < slept                       # nor in the floor's
    # The checkpoint clock the runner got leaves the slices out as well.
    run_clock = clocks[0]
    assert clock.perf_counter() - run_clock() >= slept - 0.01


def test_start_up_loads_perceptions_kernels_before_the_run(tmp_path, write_toml, capsys,
                                                          monkeypatch):
    # Else their load (0.2 s) is timed as the run's first percept.
    from perception import compiled

    monkeypatch.setattr(compiled, "_KERNELS", None)
    assert _at_run_start(monkeypatch, write_toml, lambda: compiled._KERNELS is not None) \
        == [True]


def _at_run_start(monkeypatch, write_toml, probe) -> list:
    """``probe()`` as a short kinematic bench starts its timed run."""
    import tamwg_mj.api

    seen = []
    real = tamwg_mj.api.run_protocol

    def run_protocol(*args, **kw):
        seen.append(probe())
        return real(*args, **kw)

    monkeypatch.setattr(tamwg_mj.api, "run_protocol", run_protocol)
    cfg = write_toml(SHORT, "short.toml")
    assert main(["bench", "--world", "kinematic", "--config", str(cfg), "--quiet",
                 "--model-steps", "7"]) == 0
    return seen


def test_the_bare_model_steps_are_whole_steps(monkeypatch):
    # A look again skips every module: timed among the steps, it made the figure too small.
    from tamwg_mj.commands.bench import bare_model_step_ms
    from tamwg_mj.config.run import load_run_config
    from tamwg_mj.model.agent import TamWgAgent

    kinds = []
    real = TamWgAgent.step

    def step(self, *args, **kw):
        decision = real(self, *args, **kw)
        kinds.append(decision.look_again)
        return decision

    monkeypatch.setattr(TamWgAgent, "step", step)
    out = bare_model_step_ms(load_run_config(None), 70)
    assert len(kinds) == 50 + 70 and not any(kinds)
    assert 0 < out["min"] <= out["median"]


def test_start_up_loads_the_drive_loops_before_the_run(tmp_path, write_toml, capsys,
                                                       monkeypatch):
    # As a sweep's forked seed has them (sweep/warm.py): else their load is the first trial's.
    import sys

    from tamwg_mj.sim import drive_loops

    monkeypatch.delitem(sys.modules, "tamwg_mj.sweep.warm", raising=False)

    def loaded() -> bool:
        return "tamwg_mj.sweep.warm" in sys.modules and \
            len(drive_loops.turn_loop.signatures) > 0 and \
            len(drive_loops.move_loop.signatures) > 0

    assert _at_run_start(monkeypatch, write_toml, loaded) == [True]


@pytest.mark.render
def test_start_up_makes_the_cameras_gl_context_before_the_run(tmp_path, write_toml, capsys,
                                                              monkeypatch):
    # Else making it (0.1 s) is timed as the run's first render, which the floor leaves out.
    import tamwg_mj.api

    made = []
    real = tamwg_mj.api.run_protocol

    def run_protocol(cfg, out, **kw):
        made.append({name: sorted(w.inner.world._renderers) for name, w in kw["world"].items()})
        return real(cfg, out, **kw)

    monkeypatch.setattr(tamwg_mj.api, "run_protocol", run_protocol)
    cfg = write_toml(short_protocol(training=1), "short.toml")
    assert main(["bench", "--config", str(cfg), "--quiet", "--model-steps", "7"]) == 0
    assert made == [{"main": [(160, 120)]}]


@pytest.mark.render
def test_a_probe_mazes_world_is_timed_and_floored_with_the_run(tmp_path, write_toml, capsys,
                                                               monkeypatch):
    # Probes on a radial maze run in a world of their own: its stages are the run's (not
    # "other"), and its trials' floor is measured in its own walls.
    text = ('[mazes.radial]\npreset = "radial"\narm_length = 1.5\nplatform_radius = 0.75\n'
            '[[phase]]\nname = "habituation"\ntrials = 1\nfood = "none"\n'
            '[[phase]]\nname = "training"\ntrials = 2\nfood = "left"\nprobe_every = 2\n'
            'probe_maze = "radial"\nprobe_start = "south"\n')
    import tamwg_mj.api

    given = []
    real = tamwg_mj.api.run_protocol

    def run_protocol(cfg, out, **kw):
        given.append(kw["world"])
        return real(cfg, out, **kw)

    monkeypatch.setattr(tamwg_mj.api, "run_protocol", run_protocol)
    cfg = write_toml(text, "probes.toml")
    assert main(["bench", "--config", str(cfg), "--quiet", "--model-steps", "7"]) == 0
    out = json.loads(capsys.readouterr().out)
    stages, floor = out["stage_seconds"], out["floor"]
    assert out["trials"] == 3 and floor["slices"] == 3
    assert floor["render_sets"] == out["decisions"]
    # The run got a timed world per maze, and the stages are their sums (the probe world's
    # physics, renders and percepts were "other" before).
    worlds = given[0]
    assert sorted(worlds) == ["main", "radial"]
    for stage in ("physics", "render", "perception"):
        parts = [w.inner.timer.seconds[stage] for w in worlds.values()]
        assert min(parts) > 0 and stages[stage] == round(sum(parts), 4)
    assert stages["model"] == round(sum(w.model_s for w in worlds.values()), 4)


_CONFIGS = sorted(p.name for p in (Path(__file__).resolve().parents[1] / "configs").glob("*.toml"))


@pytest.mark.parametrize("name", _CONFIGS)
def test_the_bench_runs_every_shipped_config(name, capsys):
    # Every protocol a user is shown (water, blocks, probe mazes) goes through the bench's
    # timed worlds (a kinematic run: seconds each).
    config = Path(__file__).resolve().parents[1] / "configs" / name
    assert main(["bench", "--world", "kinematic", "--config", str(config), "--quiet",
                 "--model-steps", "7"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["trials"] > 0 and out["decisions"] > 0
