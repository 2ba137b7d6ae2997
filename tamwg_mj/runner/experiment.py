"""The experiment: the protocol's phases and trials, and the run's outputs.

Outputs in the run folder: ``trials.jsonl`` (one line per trial, written as the trial ends)
and ``summary.json`` (per phase and totals, the full config and package versions).
"""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path
from typing import Callable

from tamwg_mj.config.loader import to_dict
from tamwg_mj.config.run import RunConfig
from tamwg_mj.model.agent import TamWgAgent
from tamwg_mj.runner.summary import summarise
from tamwg_mj.runner.trial import StepHook, TrialRecord, run_trial
from tamwg_mj.worlds.base import TrialWorld

TrialHook = Callable[[TrialRecord], None]


def make_world(cfg: RunConfig) -> TrialWorld:
    """The world the config asks for."""
    if cfg.world == "kinematic":
        from tamwg_mj.worlds.kinematic import KinematicWorld
        return KinematicWorld(cfg.maze, cfg.trial, cfg.robot.reach_radius)
    from tamwg_mj.worlds.physics import PhysicsWorld
    return PhysicsWorld(cfg)


def run_experiment(cfg: RunConfig, out_dir: Path, *, world: TrialWorld | None = None,
                   on_trial: TrialHook | None = None, on_step: StepHook | None = None,
                   on_phase: Callable[[str], None] | None = None) -> dict:
    """Run the whole protocol; returns the summary (also written to ``summary.json``)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    wall0 = time.perf_counter()
    agent = TamWgAgent(cfg.model, cfg.maze, cfg.seed)
    own_world = world is None
    world = make_world(cfg) if world is None else world
    records: list[TrialRecord] = []
    phase_nodes: dict[str, int] = {}
    trial_no = 0
    try:
        with (out_dir / "trials.jsonl").open("w") as fh:
            for phase in cfg.phase:
                if on_phase is not None:
                    on_phase(phase.name)
                arms: set[str] = set()
                for k in range(1, phase.trials + 1):
                    trial_no += 1
                    rec = run_trial(world, agent, cfg.maze, phase, cfg.trial,
                                    phase_trial=k, trial=trial_no, on_step=on_step)
                    records.append(rec)
                    fh.write(json.dumps(dataclasses.asdict(rec), sort_keys=True) + "\n")
                    fh.flush()
                    if on_trial is not None:
                        on_trial(rec)
                    if rec.choice != "none":
                        arms.add(rec.choice)
                    if phase.until_both_arms and arms >= {"left", "right"}:
                        break
                phase_nodes[phase.name] = agent.WorldGraphL.n_nodes
    finally:
        if own_world:
            world.close()
    summary = summarise(records, cfg, phase_nodes, wall_time_s=time.perf_counter() - wall0,
                        config=to_dict(cfg))
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2, sort_keys=True) + "\n")
    return summary
