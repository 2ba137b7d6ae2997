"""Probe trials over seeds: the arm a rat chose on each probe, as an angle from its start
heading (clockwise: -90 the T's left arm, +90 its right), and O'Keefe's measures of how the
choice moves from the old goal to the new one."""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

OLD_GOAL, NEW_GOAL = -90, 90
INTERMEDIATE = (-45, 0, 45)


def _ranks(v: Sequence[float]) -> np.ndarray:
    """Ranks 1..n, ties given their average rank (as Spearman's rho needs)."""
    a = np.asarray(v, dtype=float)
    order = np.argsort(a, kind="stable")
    ranks = np.empty(len(a))
    ranks[order] = np.arange(1, len(a) + 1)
    for value in np.unique(a):
        tie = a == value
        ranks[tie] = ranks[tie].mean()
    return ranks


def spearman(x: Sequence[float], y: Sequence[float]) -> float | None:
    """Spearman's rank correlation; None with fewer than 3 pairs or a constant series."""
    if len(x) < 3:
        return None
    rx, ry = _ranks(x), _ranks(y)
    if rx.std() == 0 or ry.std() == 0:
        return None
    return float(np.corrcoef(rx, ry)[0, 1])


def intermediate_choices(angles: Sequence[int | None]) -> int | None:
    """Probes choosing an arm between the goals (-45, 0, +45) after the last old-goal probe
    that comes before the first new-goal probe, and before that new-goal probe; None when no
    probe reached the new goal."""
    first_new = next((i for i, a in enumerate(angles) if a == NEW_GOAL), None)
    if first_new is None:
        return None
    last_old = max((i for i in range(first_new) if angles[i] == OLD_GOAL), default=-1)
    return sum(a in INTERMEDIATE for a in angles[last_old + 1:first_new])


def seed_probes(trials: Sequence[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per phase with probes: the probes' trial numbers and angles, the intermediate
    choices, and Spearman's rho of angle against probe number (probes into no arm skipped)."""
    out: dict[str, dict[str, Any]] = {}
    for t in trials:
        if t.get("probe"):
            ph = out.setdefault(t["phase"], {"phase_trials": [], "angles": []})
            ph["phase_trials"].append(t["phase_trial"])
            ph["angles"].append(t.get("arm_angle_deg"))
    for ph in out.values():
        pairs = [(k, a) for k, a in enumerate(ph["angles"], 1) if a is not None]
        ph["intermediate"] = intermediate_choices(ph["angles"])
        ph["spearman"] = spearman([k for k, _ in pairs], [a for _, a in pairs])
    return out


def aggregate_probes(per_seed: Sequence[dict[str, dict[str, Any]]]) -> dict[str, Any]:
    """Per phase: every seed's probe angles, the mean angle per probe number, the mean number
    of intermediate choices and the median rho over seeds."""
    phases = sorted({name for s in per_seed for name in s})
    out: dict[str, Any] = {}
    for name in phases:
        seeds = [s.get(name, {"angles": [], "intermediate": None, "spearman": None})
                 for s in per_seed]
        n = max(len(s["angles"]) for s in seeds)
        mean = []
        for k in range(n):
            vals = [s["angles"][k] for s in seeds if k < len(s["angles"])
                    and s["angles"][k] is not None]
            mean.append(float(np.mean(vals)) if vals else None)
        inter = [s["intermediate"] for s in seeds]
        rho = [s["spearman"] for s in seeds]
        known = [v for v in inter if v is not None]
        rhos = [v for v in rho if v is not None]
        out[name] = {
            "angles": [s["angles"] for s in seeds], "mean_angle": mean,
            "intermediate": inter,
            "intermediate_mean": float(np.mean(known)) if known else None,
            "new_goal_reached": len(known), "spearman": rho,
            "spearman_median": float(np.median(rhos)) if rhos else None,
        }
    return out
