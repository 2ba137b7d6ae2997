"""The experiment: the protocol's phases and trials, and the run's outputs.

Outputs in the run folder: ``config.toml`` (the full config, so the run can be resumed),
``trials.jsonl`` (one line per trial, written as the trial ends), a checkpoint after every
trial (runner/checkpoint.py) and ``summary.json`` (per phase and totals, the full config and
package versions) at the end; with ``activity`` on, ``activity/`` (tamwg_mj.activity), one
file per trial, written before the trial's line.
"""

from __future__ import annotations

import dataclasses
import errno
import json
import math
import os
import time
from pathlib import Path
from typing import Any, Callable, Mapping

from tamwg_mj.accel import fdl_kernel
from tamwg_mj.activity import open_activity
from tamwg_mj.config.dump import to_toml
from tamwg_mj.config.loader import to_dict
from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.config.mazeset import MAIN, run_bounds
from tamwg_mj.config.run import RunConfig, load_run_config
from tamwg_mj.errors import UserError
from tamwg_mj.files import atomic_write_bytes, parse_json, read_regular
from tamwg_mj.model.agent import TamWgAgent
from tamwg_mj.runner.checkpoint import (POINTER, RunState, has_checkpoint, read_checkpoint,
                                        run_identity, write_checkpoint)
from tamwg_mj.runner.plan import TrialPlan, arms_to_visit, plan_trial, trial_start  # noqa: F401
from tamwg_mj.runner.protocol import Protocol
from tamwg_mj.runner.runfolder import RunFolder
from tamwg_mj.runner.summary import summarise
from tamwg_mj.runner.trial import StepHook, TrialRecord, run_trial
from tamwg_mj.worlds.base import TrialWorld

TrialHook = Callable[[TrialRecord], None]
CONFIG_FILE = "config.toml"
# Writes that fail for want of space or a file-size limit: the run stops, resumable.
DISK_FULL = (errno.ENOSPC, errno.EFBIG, errno.EDQUOT)
TRIALS_FILE = "trials.jsonl"
SUMMARY_FILE = "summary.json"
MAX_TRIALS_BYTES = 2**30   # 100000 trials of a few hundred bytes each fit many times over


def make_world(cfg: RunConfig, maze: MazeConfig | None = None) -> TrialWorld:
    """The world the config asks for, built around ``maze`` (None: ``[maze]``)."""
    maze = cfg.maze if maze is None else maze
    if cfg.world == "kinematic":
        from tamwg_mj.worlds.kinematic import KinematicWorld
        return KinematicWorld(maze, cfg.robot.reach_radius, cfg.robot.body_radius,
                              cfg.perception.look_for_food)
    from tamwg_mj.worlds.physics import PhysicsWorld
    return PhysicsWorld(cfg, maze)


class MazeWorlds:
    """One world per maze of the run, each built when its first trial comes; the rat is
    carried between them. ``main``: a world the caller made for ``[maze]``, or the caller's
    worlds by maze name (kept open: the caller closes them)."""

    def __init__(self, cfg: RunConfig,
                 main: TrialWorld | Mapping[str, TrialWorld] | None = None) -> None:
        self.cfg = cfg
        if isinstance(main, Mapping):
            self.given = dict(main)
        else:
            self.given = {MAIN: main} if main is not None else {}
        self.own: dict[str, TrialWorld] = {}

    def get(self, plan: TrialPlan) -> TrialWorld:
        world = self.given.get(plan.maze_name, self.own.get(plan.maze_name))
        if world is None:
            world = self.own[plan.maze_name] = make_world(self.cfg, plan.maze)
        return world

    def close(self) -> None:
        for world in self.own.values():
            world.close()
        self.own.clear()


def resume_config(run_dir: Path) -> RunConfig:
    """The config a run folder was started with."""
    path = run_dir / CONFIG_FILE
    if path.is_symlink() or not path.is_file():
        raise UserError(f"'{run_dir}' is not a run folder ({CONFIG_FILE} missing): give the "
                        "--out folder of the run to resume")
    return load_run_config(path)


_RECORD_FIELDS = {f.name: f.type for f in dataclasses.fields(TrialRecord)}
# Fields added since trials.jsonl began, with the value an older line stands for.
_LATER_FIELDS = {"strategy": ""}
_JSON_TYPES = {"str": str, "int": int, "bool": bool, "float": (int, float),
               "list[str]": list, "int | None": (int, type(None))}


def _record(line: str) -> TrialRecord | None:
    """A trial record from one line of trials.jsonl, or None when the line is damaged."""
    try:
        data = parse_json(line)
    except ValueError:
        return None
    if not isinstance(data, dict):
        return None
    data = {**{k: v for k, v in _LATER_FIELDS.items() if k not in data}, **data}
    if set(data) != set(_RECORD_FIELDS):
        return None
    for key, tp in _RECORD_FIELDS.items():
        v = data[key]
        if not isinstance(v, _JSON_TYPES[str(tp)]) or (
                tp in ("int", "float", "int | None") and isinstance(v, bool)):
            return None
    if not all(isinstance(a, str) for k in ("arms", "blocks", "places") for a in data[k]):
        return None
    return TrialRecord(**data)


def _read_trials(path: Path, keep: int) -> list[TrialRecord]:
    """The first ``keep`` trial records of trials.jsonl (later lines are a cut-off trial)."""
    try:
        lines = read_regular(path, MAX_TRIALS_BYTES).decode("utf-8").splitlines() \
            if path.exists() else []
    except (OSError, UnicodeDecodeError):
        lines = None
    if lines is None or len(lines) < keep:
        found = "is unreadable" if lines is None else f"has {len(lines)} trials"
        raise UserError(f"'{path}' {found} but the checkpoint counts {keep}: the run folder "
                        "was changed by hand; start it again with --force")
    records = [_record(line) for line in lines[:keep]]
    for i, rec in enumerate(records):
        if rec is None or rec.trial != i + 1:
            raise UserError(f"'{path}' line {i + 1} is not a trial record of this run: the run "
                            "folder was changed by hand; start it again with --force")
    return records  # type: ignore[return-value]


def _line(rec: TrialRecord) -> str:
    return json.dumps(dataclasses.asdict(rec), sort_keys=True) + "\n"


def build_agent(cfg: RunConfig) -> TamWgAgent:
    """The model of a run, on the feature detector backend the config names: it knows the
    landmarks' identities (the posts every maze of the run shares) and the extent of its
    maps (every maze of the run), never a maze."""
    return TamWgAgent(cfg.model, tuple(p.colour for p in cfg.maze.posts), run_bounds(cfg),
                      cfg.seed, fdl_kernel=fdl_kernel(cfg.fdl_backend))


def run_experiment(cfg: RunConfig, out_dir: Path, *,
                   world: TrialWorld | Mapping[str, TrialWorld] | None = None,
                   on_trial: TrialHook | None = None, on_step: StepHook | None = None,
                   on_phase: Callable[[str], None] | None = None,
                   resume: bool = False, force: bool = False,
                   folder: RunFolder | None = None,
                   storage_s: dict[str, float] | None = None,
                   clock: Callable[[], float] = time.perf_counter) -> dict:
    """Run the whole protocol (or the rest of it, with ``resume``); returns the summary.

    The run holds ``out_dir``'s lock throughout (``folder``: a RunFolder the caller has
    already locked). A fresh run needs an empty folder, or ``force`` to clear the run files
    in it; ``resume`` continues from the checkpoint, which must belong to ``cfg``.
    ``world``: the world of ``[maze]``, or worlds by maze name (others are built as needed).
    ``storage_s`` (for ``tamwg bench``) collects the seconds spent making the trial lines
    durable and writing checkpoints; ``clock`` is the one ``checkpoint_every_s`` is counted
    on (the bench's leaves out the time its floor's slices take between trials).
    """
    if folder is None:
        with RunFolder(out_dir) as own:
            return run_experiment(cfg, out_dir, world=world, on_trial=on_trial,
                                  on_step=on_step, on_phase=on_phase, resume=resume,
                                  force=force, folder=own, storage_s=storage_s,
                                  clock=clock)
    try:
        return _run_locked(cfg, out_dir, folder, world, on_trial, on_step, on_phase, resume,
                           force, {} if storage_s is None else storage_s, clock)
    except OSError as exc:
        if exc.errno in DISK_FULL:
            raise UserError(f"cannot write to run folder '{out_dir}' ({exc.strerror}): the "
                            "finished trials are kept; free space, then continue with tamwg "
                            f"run --resume {out_dir}") from None
        raise


def _begin(cfg: RunConfig, out_dir: Path, folder: RunFolder, agent: TamWgAgent, resume: bool,
           force: bool) -> tuple[RunState, list[TrialRecord]]:
    """The run's state and its finished trials: from the checkpoint, or a fresh start."""
    text = to_toml(cfg, "tamwg-mj run config")
    run_id = run_identity(text)
    trials_path = out_dir / TRIALS_FILE
    if resume:
        folder.refuse_links((CONFIG_FILE, TRIALS_FILE, POINTER, SUMMARY_FILE))
        folder.clean_temps()
        saved = resume_config(out_dir)
        if run_identity(to_toml(saved, "tamwg-mj run config")) != run_id:
            raise UserError(f"the config given differs from '{out_dir / CONFIG_FILE}': resume "
                            "with the run folder's own config")
        if has_checkpoint(out_dir):
            state = read_checkpoint(out_dir, agent, run_id)
            records = _read_trials(trials_path, state.trials_done)
        else:                       # killed before its first checkpoint: from the start
            state, records = RunState(run_id=run_id), []
        atomic_write_bytes(trials_path, "".join(_line(r) for r in records).encode(),
                           durable=True)
        return state, records
    if not folder.prepared:
        folder.prepare_fresh(force)
    atomic_write_bytes(out_dir / CONFIG_FILE, text.encode(), durable=True)
    atomic_write_bytes(trials_path, b"", durable=True)
    return RunState(run_id=run_id), []


def _run_locked(cfg: RunConfig, out_dir: Path, folder: RunFolder,
                world: TrialWorld | Mapping[str, TrialWorld] | None,
                on_trial: TrialHook | None, on_step: StepHook | None,
                on_phase: Callable[[str], None] | None, resume: bool, force: bool,
                storage_s: dict[str, float], clock: Callable[[], float]) -> dict:
    wall0 = time.perf_counter()
    agent = build_agent(cfg)
    trials_path = out_dir / TRIALS_FILE
    state, records = _begin(cfg, out_dir, folder, agent, resume, force)
    activity = open_activity(cfg, out_dir, state.trials_done)   # None unless cfg.activity
    on_step = activity.hook(on_step) if activity else on_step
    resumed_at = state.trials_done if resume else None
    # Wall time of the trials an earlier (killed) session ran, so totals cover the whole run.
    prior_wall = sum(r.wall_time_s for r in records)
    worlds = MazeWorlds(cfg, world)
    protocol = Protocol(cfg, state)
    try:
        with trials_path.open("a") as fh:
            last_phase = -1
            last_checkpoint = clock()
            while not protocol.finished:
                nxt = protocol.next_trial()
                if on_phase is not None and state.phase_index != last_phase:
                    on_phase(nxt.phase.name)      # a phase starts (or a resumed one goes on)
                last_phase = state.phase_index
                plan = nxt.plan
                rec = run_trial(worlds.get(plan), agent, plan.maze, nxt.phase, cfg.trial,
                                phase_trial=nxt.phase_trial, trial=nxt.trial, start=plan.start,
                                on_step=on_step, probe=plan.probe, maze_name=plan.maze_name,
                                trained=plan.trained)
                if activity:    # before the line and checkpoint: a resume redoes it
                    activity.write_trial(rec)
                records.append(rec)
                t0 = time.perf_counter()
                # Flushed to the OS at once (a reader, or a run killed with kill -9, sees the
                # line); synced to disk only before the next checkpoint, below.
                fh.write(_line(rec))
                fh.flush()
                t1 = time.perf_counter()
                phase_over = protocol.done(rec, agent.WorldGraphL.n_nodes)
                # A checkpoint costs a few ms per MB of the model's state: one every
                # checkpoint_every_s, at each phase's end and at the end. A run killed between
                # them resumes from the last and runs the trials since again, which gives the
                # same lines (every draw is seeded by the run and the trial).
                if phase_over or protocol.finished or \
                        clock() - last_checkpoint >= cfg.checkpoint_every_s:
                    # The lines the checkpoint counts reach the disk before it does: after a
                    # power loss a resume finds them all (it redoes any later ones).
                    os.fsync(fh.fileno())
                    write_checkpoint(out_dir, agent, state)
                    last_checkpoint = clock()
                t2 = time.perf_counter()
                storage_s["trial_lines"] = storage_s.get("trial_lines", 0.0) + t1 - t0
                storage_s["checkpoint"] = storage_s.get("checkpoint", 0.0) + t2 - t1
                if on_trial is not None:
                    on_trial(rec)
    finally:
        worlds.close()
        if activity:
            storage_s["activity"] = activity.seconds
    summary = summarise(records, cfg, state.phase_nodes,
                        wall_time_s=prior_wall + time.perf_counter() - wall0, config=to_dict(cfg))
    summary["resumed_at_trial"] = resumed_at
    atomic_write_bytes(out_dir / SUMMARY_FILE, (json.dumps(
        finite_json(summary), indent=2, sort_keys=True, allow_nan=False) + "\n").encode())
    return summary


def finite_json(obj: Any) -> Any:
    """``obj`` with every non-finite float as None (null: undefined), so the file is JSON."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: finite_json(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite_json(v) for v in obj]
    return obj
