"""summary.json: per-phase figures of a run, totals, the config and package versions."""

from __future__ import annotations

from functools import lru_cache
from importlib import metadata
from typing import Any

from perception.ahead import direction_depths
from perception.openings import opening_depth
from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.config.mazeset import maze_named, phase_maze
from tamwg_mj.config.run import RunConfig
from tamwg_mj.maze.checks import expected_wg_nodes
from tamwg_mj.runner.trial import TrialRecord, is_correct

CRITERION_RUN = 5      # consecutive correct choices that make the criterion
VERSIONED = ("tamwg-mj", "numpy", "numba", "mujoco", "dm-control", "opencv-python-headless",
             "rerun-sdk")


OUTCOMES = ("food", "water", "arm_end", "timeout", "wall_limit", "step_limit", "unstable")


def trials_to_criterion(correct: list[bool], run: int = CRITERION_RUN) -> int | None:
    """The first (1-based) trial from which ``run`` consecutive choices are correct."""
    streak = 0
    for i, ok in enumerate(correct):
        streak = streak + 1 if ok else 0
        if streak == run:
            return i - run + 2
    return None


def package_versions() -> dict[str, str | None]:
    """The versions of the packages a result depends on (None: not installed)."""
    return dict(_package_versions())


@lru_cache(maxsize=1)
def _package_versions() -> tuple[tuple[str, str | None], ...]:
    # Read once a process (35 ms: each reads and parses a METADATA file); a sweep's fork
    # server reads them before it forks its seeds. Installs do not change during a run.
    out: list[tuple[str, str | None]] = []
    for name in VERSIONED:
        try:
            out.append((name, metadata.version(name)))
        except metadata.PackageNotFoundError:
            out.append((name, None))
    return tuple(out)


def expected_nodes(cfg: RunConfig, maze: MazeConfig | None = None) -> int:
    """World-graph nodes the paper's rule gives for ``maze`` (None: ``[maze]``) after full
    exploration."""
    return _expected((maze or cfg.maze).layout_maze, cfg.robot.body_radius)


@lru_cache(maxsize=16)
def _expected(maze: Any, half_width: float) -> int:
    return expected_wg_nodes(maze, half_width,
                             direction_depths(opening_depth(maze.corridor_width)))


def probe_summary(records: list[TrialRecord]) -> dict[str, Any]:
    """A phase's probe trials: when they came, where and what the rat chose."""
    probes = [r for r in records if r.probe]
    return {
        "phase_trials": [r.phase_trial for r in probes],
        "trials": [r.trial for r in probes],
        "mazes": [r.maze for r in probes],
        "choices": [r.choice for r in probes],
        "arm_angles_deg": [r.arm_angle_deg for r in probes],
        "strategies": [r.strategy for r in probes],
        "rewarded": sum(r.rewarded for r in probes),
    }


def phase_summary(records: list[TrialRecord], wg_nodes_end: int | None,
                  expected: int | None = None) -> dict[str, Any]:
    # Probes are scored apart: the correct rate and the criterion count the regular trials.
    correct = [is_correct(r) for r in records if not r.probe]
    scored = [c for c in correct if c is not None]
    return {
        "trials": len(records),
        "correct_rate": (sum(scored) / len(scored)) if scored else None,
        "trials_to_criterion": trials_to_criterion(scored) if scored else None,
        "wg_nodes_end": wg_nodes_end,
        "expected_wg_nodes": expected,
        "choices": [r.choice for r in records],
        "outcomes": {o: sum(r.outcome == o for r in records) for o in OUTCOMES},
        "sim_time_s": round(sum(r.sim_time_s for r in records), 6),
        "probes": probe_summary(records),
    }


def maze_summary(cfg: RunConfig, maze: MazeConfig) -> dict[str, Any]:
    layout = maze.layout_maze
    return {"preset": maze.preset, "places": list(layout.place_names), "arms": list(layout.arms),
            "expected_wg_nodes": expected_nodes(cfg, maze)}


def summarise(records: list[TrialRecord], cfg: RunConfig, phase_nodes: dict[str, int], *,
              wall_time_s: float, config: dict[str, Any]) -> dict[str, Any]:
    phases = {}
    for phase in cfg.phase:
        recs = [r for r in records if r.phase == phase.name]
        expected = expected_nodes(cfg, maze_named(cfg, phase_maze(phase)))
        phases[phase.name] = phase_summary(recs, phase_nodes.get(phase.name), expected)
    sim = sum(r.sim_time_s for r in records)
    return {
        "format_version": 2,       # 2: probes per phase, the run's other mazes
        "seed": cfg.seed,
        "world": cfg.world,
        "maze": maze_summary(cfg, cfg.maze),
        "mazes": {name: maze_summary(cfg, maze) for name, maze in cfg.mazes.items()},
        "phases": phases,
        "totals": {
            "trials": len(records),
            "decisions": sum(r.decisions for r in records),
            "rewarded": sum(r.rewarded for r in records),
            "timeouts": sum(r.outcome == "timeout" for r in records),
            "sim_time_s": round(sim, 6),
            "wall_time_s": round(wall_time_s, 3),
            "sim_per_wall": round(sim / wall_time_s, 3) if wall_time_s > 0 else None,
            "wg_nodes": records[-1].wg_nodes if records else 0,
            "merges": records[-1].merges if records else 0,
        },
        "config": config,
        "versions": package_versions(),
    }
