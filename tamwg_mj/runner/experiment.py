"""The experiment: the protocol's phases and trials, and the run's outputs.

Outputs in the run folder: ``config.toml`` (the full config, so the run can be resumed),
``trials.jsonl`` (one line per trial, written as the trial ends), a checkpoint after every
trial (runner/checkpoint.py) and ``summary.json`` (per phase and totals, the full config and
package versions) at the end.
"""

from __future__ import annotations

import dataclasses
import json
import os
import time
from pathlib import Path
from typing import Callable

import numpy as np

from tamwg_mj.accel import fdl_kernel
from tamwg_mj.config.dump import to_toml
from tamwg_mj.config.loader import to_dict
from tamwg_mj.config.run import PhaseConfig, RunConfig, load_run_config
from tamwg_mj.errors import UserError
from tamwg_mj.model.agent import TamWgAgent
from tamwg_mj.model.state_io import atomic_write_bytes
from tamwg_mj.runner.checkpoint import RunState, read_checkpoint, write_checkpoint
from tamwg_mj.runner.summary import summarise
from tamwg_mj.runner.trial import StepHook, TrialRecord, run_trial
from tamwg_mj.worlds.base import TrialWorld

TrialHook = Callable[[TrialRecord], None]
CONFIG_FILE = "config.toml"
TRIALS_FILE = "trials.jsonl"


def make_world(cfg: RunConfig) -> TrialWorld:
    """The world the config asks for."""
    if cfg.world == "kinematic":
        from tamwg_mj.worlds.kinematic import KinematicWorld
        return KinematicWorld(cfg.maze, cfg.robot.reach_radius, cfg.robot.body_radius)
    from tamwg_mj.worlds.physics import PhysicsWorld
    return PhysicsWorld(cfg)


def resume_config(run_dir: Path) -> RunConfig:
    """The config a run folder was started with."""
    path = run_dir / CONFIG_FILE
    if not path.is_file():
        raise UserError(f"'{run_dir}' is not a run folder ({CONFIG_FILE} missing): give the "
                        "--out folder of the run to resume")
    return load_run_config(path)


def _read_trials(path: Path, keep: int) -> list[TrialRecord]:
    """The first ``keep`` trial records of trials.jsonl (later lines are a cut-off trial)."""
    lines = path.read_text().splitlines() if path.exists() else []
    if len(lines) < keep:
        raise UserError(f"'{path}' has {len(lines)} trials but the checkpoint counts {keep}: "
                        "the run folder was changed by hand; start it again with --force")
    return [TrialRecord(**json.loads(line)) for line in lines[:keep]]


def _line(rec: TrialRecord) -> str:
    return json.dumps(dataclasses.asdict(rec), sort_keys=True) + "\n"


def build_agent(cfg: RunConfig) -> TamWgAgent:
    """The model of a run, on the feature detector backend the config names: it knows the
    landmarks' identities and the extent of its maps, never the maze."""
    return TamWgAgent(cfg.model, tuple(p.colour for p in cfg.maze.posts),
                      cfg.maze.layout_maze.bounds, cfg.seed,
                      fdl_kernel=fdl_kernel(cfg.fdl_backend))


def trial_start(cfg: RunConfig, phase: PhaseConfig, phase_trial: int, trial: int) -> str:
    """The start place of a trial: the phase's (in turn or drawn, seeded by the trial so a
    resumed run draws the same), else the maze's."""
    starts = phase.starts
    if not starts:
        return cfg.maze.start_place or cfg.maze.layout_maze.start
    if phase.start_order == "random":
        rng = np.random.default_rng(np.random.SeedSequence([cfg.seed, trial, 0x57A7]))
        return starts[int(rng.integers(len(starts)))]
    return starts[(phase_trial - 1) % len(starts)]


def arms_to_visit(cfg: RunConfig, phase: PhaseConfig) -> set[str]:
    """The arms a phase that runs until every arm was entered waits for: all but the
    start arms'."""
    layout = cfg.maze.layout_maze
    starts = phase.starts or (cfg.maze.start_place or layout.start,)
    start_arms = {layout.arm_at(*cfg.maze.place_pose(s)[:2]) for s in starts}
    return set(layout.arms) - start_arms


def run_experiment(cfg: RunConfig, out_dir: Path, *, world: TrialWorld | None = None,
                   on_trial: TrialHook | None = None, on_step: StepHook | None = None,
                   on_phase: Callable[[str], None] | None = None,
                   resume: bool = False) -> dict:
    """Run the whole protocol (or the rest of it, with ``resume``); returns the summary."""
    out_dir.mkdir(parents=True, exist_ok=True)
    wall0 = time.perf_counter()
    agent = build_agent(cfg)
    trials_path = out_dir / TRIALS_FILE
    if resume:
        state = read_checkpoint(out_dir, agent)
        records = _read_trials(trials_path, state.trials_done)
        atomic_write_bytes(trials_path, "".join(_line(r) for r in records).encode())
    else:
        state, records = RunState(), []
        atomic_write_bytes(out_dir / CONFIG_FILE, to_toml(cfg, "tamwg-mj run config").encode())
        trials_path.write_text("")
    resumed_at = state.trials_done if resume else None
    # Wall time of the trials an earlier (killed) session ran, so totals cover the whole run.
    prior_wall = sum(r.wall_time_s for r in records)
    own_world = world is None and not state.finished
    if world is None and not state.finished:
        world = make_world(cfg)
    try:
        with trials_path.open("a") as fh:
            while state.phase_index < len(cfg.phase):
                phase = cfg.phase[state.phase_index]
                if on_phase is not None:
                    on_phase(phase.name)
                to_visit = arms_to_visit(cfg, phase)
                while True:
                    k = state.phase_trial + 1
                    n = state.trials_done + 1
                    rec = run_trial(world, agent, cfg.maze, phase, cfg.trial, phase_trial=k,
                                    trial=n, start=trial_start(cfg, phase, k, n),
                                    on_step=on_step)
                    records.append(rec)
                    fh.write(_line(rec))
                    fh.flush()
                    os.fsync(fh.fileno())
                    state.phase_trial, state.trials_done = k, state.trials_done + 1
                    for arm in rec.arms:
                        if arm not in state.arms_seen:
                            state.arms_seen.append(arm)
                    explored = to_visit <= set(state.arms_seen)
                    phase_over = k >= phase.trials or (phase.until_all_arms and explored)
                    if phase_over:
                        state.phase_nodes[phase.name] = agent.WorldGraphL.n_nodes
                        state.phase_index += 1
                        state.phase_trial, state.arms_seen = 0, []
                    state.finished = state.phase_index >= len(cfg.phase)
                    write_checkpoint(out_dir, agent, state)
                    if on_trial is not None:
                        on_trial(rec)
                    if phase_over:
                        break
    finally:
        if own_world and world is not None:
            world.close()
    summary = summarise(records, cfg, state.phase_nodes,
                        wall_time_s=prior_wall + time.perf_counter() - wall0, config=to_dict(cfg))
    summary["resumed_at_trial"] = resumed_at
    atomic_write_bytes(out_dir / "summary.json",
                       (json.dumps(summary, indent=2, sort_keys=True) + "\n").encode())
    return summary
