"""tamwg bench: the figures it prints add up (stages to the wall time) and start-up is
timed apart from the run."""

from __future__ import annotations

import json

import pytest

from tamwg_mj.cli import main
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
    # The floor: the mean of the one measured after the run and the one its rates, sampled
    # before the run, give; their difference says how the machine's speed moved.
    before, after = floor["floor_before_s"], floor["floor_after_s"]
    assert before > 0 and after > 0
    assert floor["floor_s"] == pytest.approx((before + after) / 2, abs=3e-4)
    assert floor["floor_drift"] == pytest.approx(after / before - 1, abs=1e-3 + 1e-3 / before)
    # Each printed ratio is the unrounded quotient; recomputed from printed (4-decimal)
    # seconds it can differ by the rounding's propagation, plus the ratio's own rounding.
    for ratio, num, num_half_unit, den in (
            (floor["ratio_to_floor"], out["wall_time_s"], 5e-4, floor["floor_s"]),
            (floor["physics_stage_over_bare"], stages["physics"], 5e-5, floor["physics_s"]),
            (floor["render_stage_over_bare"], stages["render"], 5e-5, floor["render_s"])):
        assert den > 0
        slack = (num_half_unit + num / den * 5e-5) / den + 5e-4
        assert ratio == pytest.approx(num / den, abs=slack)


def _floor_with(monkeypatch, after_s: float, before_rates: tuple[float, float]) -> dict:
    """``bench._floor`` of a run of 100 simulated s and 10 decisions, the floor after the run
    scripted (physics and renders half each)."""
    from tamwg_mj.commands import bench
    from tamwg_mj.config.run import load_run_config
    from tamwg_mj.sim import floor

    monkeypatch.setattr(floor, "run_floor", lambda maze, robot, sim, renders: {
        "physics_s": after_s / 2, "render_s": after_s / 2, "floor_s": after_s})
    return bench._floor(load_run_config(None), {"sim_time_s": 100.0, "decisions": 10}, 4.0,
                        {"physics": 2.0, "render": 1.0}, before_rates)


def test_the_floor_is_before_and_after_and_a_drift_is_said(monkeypatch, capsys):
    # Before: 0.01 s a simulated second and 0.1 s a render set: 1.0 + 1.0 = 2.0 s.
    steady = _floor_with(monkeypatch, 2.1, (0.01, 0.1))
    assert (steady["floor_before_s"], steady["floor_after_s"]) == (2.0, 2.1)
    assert steady["floor_s"] == 2.05 and steady["floor_drift"] == 0.05
    assert steady["ratio_to_floor"] == round(4.0 / 2.05, 3)
    assert steady["physics_stage_over_bare"] == round(2.0 / 1.025, 3)
    assert capsys.readouterr().err == ""
    slowed = _floor_with(monkeypatch, 2.6, (0.01, 0.1))
    assert slowed["floor_drift"] == 0.3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "speed changed while this ran (the floor +30%" in err


def test_start_up_loads_perceptions_kernels_before_the_run(tmp_path, write_toml, capsys,
                                                          monkeypatch):
    # Else their load (0.2 s) is timed as the run's first percept.
    import tamwg_mj.api
    from perception import compiled

    monkeypatch.setattr(compiled, "_KERNELS", None)
    loaded = []
    real = tamwg_mj.api.run_protocol

    def run_protocol(*args, **kw):
        loaded.append(compiled._KERNELS is not None)
        return real(*args, **kw)

    monkeypatch.setattr(tamwg_mj.api, "run_protocol", run_protocol)
    cfg = write_toml(SHORT, "short.toml")
    assert main(["bench", "--world", "kinematic", "--config", str(cfg), "--quiet",
                 "--model-steps", "7"]) == 0
    assert loaded == [True]


@pytest.mark.render
def test_start_up_makes_the_cameras_gl_context_before_the_run(tmp_path, write_toml, capsys,
                                                              monkeypatch):
    # Else making it (0.1 s) is timed as the run's first render, which the floor leaves out.
    import tamwg_mj.api

    made = []
    real = tamwg_mj.api.run_protocol

    def run_protocol(cfg, out, **kw):
        made.append(sorted(kw["world"].inner.world._renderers))
        return real(cfg, out, **kw)

    monkeypatch.setattr(tamwg_mj.api, "run_protocol", run_protocol)
    cfg = write_toml(short_protocol(training=1), "short.toml")
    assert main(["bench", "--config", str(cfg), "--quiet", "--model-steps", "7"]) == 0
    assert made == [[(160, 120)]]
