"""Routes over seeds, on a maze with ``[[maze.routes]]`` (Tolman and Honzik's detours): which
route the rats take once trained, and which they take after meeting a block.

- For each phase with food and no blocks: per route, the fraction of the phase's last
  ``LAST`` trials whose first route it was, pooled over seeds (``pooled_wilson``).
- For each phase with blocks: per seed, the first trial of the phase on which the rat met a
  block, and the first route it took after meeting it (its detour), as a share of seeds
  (Wilson over seeds); seeds that never met the block, or took no route after it, are
  counted apart. ``all_trials`` pools the detours of every trial of the phase that met it.
"""

from __future__ import annotations

from typing import Any, Sequence

from tamwg_mj.config.run import PhaseConfig
from tamwg_mj.sweep.stats import POOLED_METHOD, WILSON_METHOD, pooled_wilson, wilson_interval

LAST = 5          # trials at the end of an open phase whose routes are scored
NONE = "none"


def _regular(trials: Sequence[dict[str, Any]], phase: str) -> list[dict[str, Any]]:
    return [t for t in trials if t["phase"] == phase and not t.get("probe")]


def _met(t: dict[str, Any]) -> bool:
    return any(p.startswith("block:") for p in t.get("places", []))


def open_phase(seeds: Sequence[Sequence[dict[str, Any]]], phase: str,
               names: Sequence[str]) -> dict[str, Any]:
    """Per route, the pooled fraction of the last LAST trials of ``phase`` taking it first."""
    lasts = [_regular(ts, phase)[-LAST:] for ts in seeds]
    out: dict[str, Any] = {"last_trials": LAST, "method": POOLED_METHOD}
    for name in [*names, NONE]:
        counts = [(sum(t.get("route", NONE) == name for t in ts), len(ts)) for ts in lasts]
        stat = pooled_wilson([s for s, _ in counts], [n for _, n in counts])
        out[name] = {**stat, "values": [round(s / n, 6) if n else None for s, n in counts]}
    return out


def block_phase(seeds: Sequence[Sequence[dict[str, Any]]], phase: PhaseConfig,
                names: Sequence[str]) -> dict[str, Any]:
    """The detour after the first meeting with the phase's blocks, over seeds."""
    firsts, pooled = [], []
    for ts in seeds:
        met = [t for t in _regular(ts, phase.name) if _met(t)]
        firsts.append(met[0] if met else None)
        pooled.append(met)
    chosen = [None if t is None else t.get("route_after_block", NONE) for t in firsts]
    n = sum(c is not None for c in chosen)
    out: dict[str, Any] = {
        "blocks": list(phase.blocks), "method": WILSON_METHOD,
        "never_met": sum(c is None for c in chosen),
        "first_trial": [None if t is None else t["phase_trial"] for t in firsts],
        "first_route": [None if t is None else t.get("route", NONE) for t in firsts],
        "detour": chosen,
    }
    first = {name: wilson_interval(sum(c == name for c in chosen), n) for name in
             [*names, NONE]}
    all_trials = {}
    for name in [*names, NONE]:
        counts = [(sum(t.get("route_after_block", NONE) == name for t in met), len(met))
                  for met in pooled]
        all_trials[name] = pooled_wilson([s for s, _ in counts], [k for _, k in counts])
    out["first_after_block"] = first
    out["all_trials"] = {**all_trials, "method": POOLED_METHOD}
    return out


def aggregate_routes(trials_by_seed: Sequence[Sequence[dict[str, Any]]],
                     phases: Sequence[PhaseConfig], names: Sequence[str]) -> dict[str, Any]:
    """The routes section of aggregate.json (empty when the maze names no routes)."""
    if not names:
        return {}
    out: dict[str, Any] = {"names": list(names), "open": {}, "blocked": {},
                           "order": [p.name for p in phases if p.food != "none"]}
    for p in phases:
        if p.food == "none":
            continue
        if p.blocks:
            out["blocked"][p.name] = block_phase(trials_by_seed, p, names)
        else:
            out["open"][p.name] = open_phase(trials_by_seed, p.name, names)
    return out


DEFINITION = ("on a maze with [[maze.routes]]: open.PHASE.ROUTE is the fraction of the "
              "last 5 trials of a phase with food and no blocks whose first route "
              "(choice place straight to the next place) was ROUTE, pooled over seeds; "
              "blocked.PHASE.first_after_block.ROUTE is the share of seeds whose first route "
              "after first meeting a block of the phase (on the first trial that met it) was "
              "ROUTE (Wilson over the seeds that met it; never_met counts the others; none: "
              "no route taken after it); all_trials pools every trial that met the block")
