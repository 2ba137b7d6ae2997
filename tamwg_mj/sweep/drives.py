"""Hunger and thirst over sessions (Hirsh 1978): how often the rat runs to the resource it
was deprived of, per session and over the last sessions of each drive, pooled over seeds.

A session is a phase with ``drive`` set; its goal is the water's arm when the rat is
thirsty, the food's when it is hungry (PhaseConfig.goal).
"""

from __future__ import annotations

from typing import Any, Sequence

from tamwg_mj.config.run import PhaseConfig
from tamwg_mj.sweep.stats import POOLED_METHOD, pooled_wilson

LAST_SESSIONS = 2       # the last sessions of each drive that are scored as learnt


def _counts(trials: Sequence[dict[str, Any]], phase: PhaseConfig) -> tuple[int, int]:
    regular = [t for t in trials if t["phase"] == phase.name and not t.get("probe")]
    return sum(t["choice"] == phase.goal for t in regular), len(regular)


def _pooled(counts: Sequence[tuple[int, int]]) -> dict[str, Any]:
    present = [c for c in counts if c[1] > 0]
    return {**pooled_wilson([s for s, _ in present], [n for _, n in present]),
            "method": POOLED_METHOD,
            "values": [round(s / n, 6) if n else None for s, n in counts]}


def aggregate_drives(per_seed_trials: Sequence[Sequence[dict[str, Any]]],
                     phases: Sequence[PhaseConfig]) -> dict[str, Any] | None:
    """The ``drives`` block of aggregate.json, or None when no phase sets a drive."""
    sessions = [p for p in phases if p.drive]
    if not sessions:
        return None
    out: dict[str, Any] = {"last_sessions": LAST_SESSIONS, "sessions": [], "by_drive": {}}
    for p in sessions:
        counts = [_counts(trials, p) for trials in per_seed_trials]
        out["sessions"].append({"phase": p.name, "drive": p.drive, "goal": p.goal,
                                "goal_rate": _pooled(counts)})
    for drive in ("hunger", "thirst"):
        mine = [p for p in sessions if p.drive == drive]
        if not mine:
            continue
        last = mine[-LAST_SESSIONS:]
        counts = [tuple(map(sum, zip(*(_counts(trials, p) for p in last))))
                  for trials in per_seed_trials]
        out["by_drive"][drive] = {"sessions": [p.name for p in mine],
                                  "last": [p.name for p in last],
                                  "last_goal_rate": _pooled(counts)}
    return out
