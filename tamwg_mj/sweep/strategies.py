"""Place or response on probe trials over seeds [Packard & McGaugh 1996]: per probe of a
phase, the share of rats that went to the trained place, made the trained turn, or neither,
each with Wilson's interval over seeds (one probe per rat)."""

from __future__ import annotations

from typing import Any, Sequence

from tamwg_mj.runner.strategy import STRATEGIES
from tamwg_mj.sweep.stats import WILSON_METHOD, wilson_interval


def seed_strategies(trials: Sequence[dict[str, Any]]) -> dict[str, dict[int, str]]:
    """Per phase: each scored probe's phase trial and strategy (trials.jsonl's ``strategy``;
    probes without one, in a phase without food, are left out)."""
    out: dict[str, dict[int, str]] = {}
    for t in trials:
        if t.get("probe") and t.get("strategy"):
            out.setdefault(t["phase"], {})[t["phase_trial"]] = t["strategy"]
    return out


def aggregate_strategies(per_seed: Sequence[dict[str, dict[int, str]]]) -> dict[str, Any]:
    """Per phase, per probe (by its phase trial): each strategy's share of the seeds that ran
    it, with its interval, and every seed's strategy (null: the seed had no such probe)."""
    out: dict[str, Any] = {}
    for name in sorted({p for s in per_seed for p in s}):
        numbers = sorted({k for s in per_seed for k in s.get(name, {})})
        probes = []
        for number, k in enumerate(numbers, 1):
            by_seed = [s.get(name, {}).get(k) for s in per_seed]
            got = [v for v in by_seed if v is not None]
            entry: dict[str, Any] = {"probe": number, "phase_trial": k, "n": len(got),
                                     "by_seed": by_seed}
            for st in STRATEGIES:
                entry[st] = {**wilson_interval(got.count(st), len(got)),
                             "count": got.count(st), "method": WILSON_METHOD}
            probes.append(entry)
        out[name] = {"probes": probes}
    return out
