"""Crash-safe run state: after every trial the run folder holds a complete checkpoint.

A checkpoint is a folder ``ckpt-NNNN`` (the agent's learned state, ``model.npz`` +
``model.json``, and the runner's counters, ``runner.json``) named by ``checkpoint.json``,
which is replaced atomically (temporary file, then rename) only once the folder is complete.
A run killed at any moment therefore finds either the old checkpoint or the new one.
``trials.jsonl`` may hold one line more than the checkpoint knows (the trial ended, the
checkpoint was not written yet): resuming cuts it back and runs that trial again, which is
deterministic, so the final file equals an uninterrupted run's.
"""

from __future__ import annotations

import json
import shutil
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from tamwg_mj.errors import UserError
from tamwg_mj.model.state_io import (atomic_write_bytes, check_compatible, read_saved,
                                    restore_agent, save_agent)

FORMAT_VERSION = 1
POINTER = "checkpoint.json"


@dataclass
class RunState:
    """Where the protocol stands after the last finished trial."""

    phase_index: int = 0          # the phase the next trial belongs to
    phase_trial: int = 0          # trials finished in that phase
    trials_done: int = 0          # trials finished over the run (lines of trials.jsonl)
    arms_seen: list[str] = field(default_factory=list)   # in the current phase
    phase_nodes: dict[str, int] = field(default_factory=dict)  # finished phases
    finished: bool = False


def write_checkpoint(run_dir: Path, agent: Any, state: RunState) -> None:
    name = f"ckpt-{state.trials_done:04d}"
    folder = run_dir / name
    if folder.exists():
        shutil.rmtree(folder)
    save_agent(agent, folder)
    runner = {"format_version": FORMAT_VERSION, "state": asdict(state)}
    atomic_write_bytes(folder / "runner.json", json.dumps(runner, sort_keys=True).encode())
    old = _pointed(run_dir)
    pointer = {"format_version": FORMAT_VERSION, "folder": name,
               "trials_done": state.trials_done}
    atomic_write_bytes(run_dir / POINTER, json.dumps(pointer).encode())
    if old is not None and old != name:
        shutil.rmtree(run_dir / old, ignore_errors=True)


def _pointed(run_dir: Path) -> str | None:
    try:
        return json.loads((run_dir / POINTER).read_text())["folder"]
    except (FileNotFoundError, KeyError, json.JSONDecodeError):
        return None


def read_checkpoint(run_dir: Path, agent: Any) -> RunState:
    """Restore ``agent`` from the run's checkpoint and return the runner's state."""
    pointer_path = run_dir / POINTER
    try:
        pointer = json.loads(pointer_path.read_text())
    except FileNotFoundError:
        raise UserError(f"'{run_dir}' holds no checkpoint ({POINTER} missing): it is not a run "
                        "folder, or the run was killed before its first trial ended; start it "
                        "again with tamwg run --force") from None
    except (json.JSONDecodeError, UnicodeDecodeError):
        raise UserError(f"checkpoint pointer '{pointer_path}' is unreadable: the run folder is "
                        "damaged; start the run again with --force") from None
    if not isinstance(pointer, dict) or not isinstance(pointer.get("folder"), str):
        raise UserError(f"checkpoint pointer '{pointer_path}' names no checkpoint folder: the "
                        "run folder is damaged; start the run again with --force")
    if pointer.get("format_version") != FORMAT_VERSION:
        raise UserError(f"checkpoint in '{run_dir}' has format version "
                        f"{pointer.get('format_version')}; this tamwg-mj reads version "
                        f"{FORMAT_VERSION}: rerun the experiment")
    folder = run_dir / pointer["folder"]
    arrays, meta = read_saved(folder)
    check_compatible(agent, meta, folder)
    try:
        runner = json.loads((folder / "runner.json").read_text())
        state = RunState(**runner["state"])
    except (FileNotFoundError, json.JSONDecodeError, KeyError, TypeError):
        raise UserError(f"checkpoint '{folder}' lacks a readable runner.json: the run folder "
                        "is damaged; start the run again with --force") from None
    if runner.get("format_version") != FORMAT_VERSION:
        raise UserError(f"checkpoint '{folder}' has runner format version "
                        f"{runner.get('format_version')}; expected {FORMAT_VERSION}")
    try:
        restore_agent(agent, arrays, meta)
    except (KeyError, ValueError) as exc:
        raise UserError(f"checkpoint '{folder}' does not fit this model ({exc}): start the run "
                        "again with --force") from None
    return state
