"""Guazzelli's lesions (model.lesion): what each cut does to the reversal, kinematic world."""

from __future__ import annotations

import dataclasses

from tamwg_mj.config.run import load_run_config
from tamwg_mj.runner.experiment import run_experiment


def _testing_choices(tmp_path, lesion: str, seed: int) -> str:
    cfg = load_run_config(None, {"world": "kinematic", "seed": seed})
    cfg = dataclasses.replace(cfg, model=dataclasses.replace(cfg.model, lesion=lesion))
    records = []
    run_experiment(cfg, tmp_path / f"{lesion}-{seed}", on_trial=records.append)
    return "".join((r.choice or "n")[0] for r in records if r.phase == "testing")


def test_without_the_world_graph_the_rat_reverses_sooner(tmp_path):
    """TAM alone unlearns only its own actor; the intact rat must also unlearn the world
    graph's expectation of the trained arm, so its reversal takes longer (the paper's
    perseveration; Guazzelli's fornix-lesioned rats switched abruptly)."""
    for seed in (0, 1):
        intact = _testing_choices(tmp_path, "none", seed)
        lesioned = _testing_choices(tmp_path, "wg", seed)
        assert lesioned.index("r") < intact.index("r"), (intact, lesioned)
        assert lesioned.endswith("rrrrr") and intact.endswith("rrrrr")
