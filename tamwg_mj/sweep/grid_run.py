"""A grid sweep: every group's seeds through one scheduler, then each group's own
aggregate and figures (as a plain sweep of that setting writes them), and at the top
the groups' headline figures side by side (aggregate.json) and their figure."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any, Sequence

from tamwg_mj.files import atomic_write_bytes
from tamwg_mj.runner.progress import Counter
from tamwg_mj.sweep.aggregate import FORMAT_VERSION
from tamwg_mj.sweep.grid import GROUPS_FILE, Grid
from tamwg_mj.sweep.names import GRID_STEM
from tamwg_mj.sweep.outputs import (AGGREGATE_FILE, Collector, headline, timing,
                                    write_aggregate, write_figures)
from tamwg_mj.sweep.scheduler import Task, run_seeds
from tamwg_mj.sweep.spec import split_tasks

GRID_KIND = "tamwg-sweep-grid"
# A group's figures at the top level: everything of its aggregate but the curves.
HEADLINE_KEYS = ("world", "seeds", "failed_seeds", "phases", "expected_wg_nodes",
                 "habituation_wg_nodes", "habituation_wg_nodes_stats",
                 "habituation_expected_nodes_rate", "training_last5_correct",
                 "testing_first3_trained", "testing_21_30_correct", "phase_correct_rate",
                 "trials_to_criterion")


def _write_json(path: Path, data: dict[str, Any]) -> None:
    atomic_write_bytes(path, (json.dumps(data, indent=2, sort_keys=True) + "\n").encode())


def grid_aggregate(grid: Grid, seeds: Sequence[int], aggs: Sequence[dict[str, Any]],
                   wall_time_s: float, jobs: int) -> dict[str, Any]:
    """The top-level aggregate.json: per group its setting and headline figures."""
    groups = [{**g.as_json(), **{k: agg[k] for k in HEADLINE_KEYS if k in agg},
               **({"routes": agg["routes"]} if agg.get("routes") else {}),
               **({"strategies": agg["strategies"]} if "strategies" in agg else {})}
              for g, agg in zip(grid.groups, aggs)]
    return {"kind": GRID_KIND, "format_version": FORMAT_VERSION, "keys": list(grid.keys),
            "seeds": list(seeds), "groups": groups,
            "definitions": aggs[0]["definitions"] if aggs else {},
            "timing": {"jobs": jobs, "wall_time_s": round(wall_time_s, 3)}}


def run_grid(args: argparse.Namespace, seeds: list[int], grid: Grid) -> int:
    """Run every group x seed into ``args.out`` with ``args.launcher`` (``args.resume``: keep
    the finished runs, continue the started ones); 1 when a seed failed, else 0."""
    from tamwg_mj.sweep.grid_figure import grid_headlines
    from tamwg_mj.sweep.strategy_figure import STRATEGY_STEM, group_label, strategy_figure

    out: Path = args.out
    _write_json(out / GROUPS_FILE, grid.document(seeds))   # says what each folder holds
    wall0 = time.perf_counter()
    tasks = [Task(s, out / g.name, g.name, tuple(g.worker_sets()))
             for g in grid.groups for s in seeds]
    total = len(tasks)
    kept, tasks = split_tasks(tasks) if args.resume else ([], tasks)
    collect = Collector(total, {g.name: sum(p.trials for p in c.phase)
                                for g, c in zip(grid.groups, grid.configs)})
    collect.begin(args.jobs, kept, [t for t in tasks if t.resume])
    try:
        outcomes = kept + run_seeds(seeds, args.jobs, out, on_done=collect, tasks=tasks,
                                    on_tick=collect.tick, launcher=args.launcher)
    finally:
        collect.close()
    aggs, n_failed = [], 0
    drawing = Counter(len(grid.groups), sys.stderr, "sweep: figures of each group")
    for k, (group, cfg) in enumerate(zip(grid.groups, grid.configs)):
        folder = out / group.name
        results = collect.results.get(group.name, [])
        failed = collect.failed.get(group.name, [])
        n_failed += len(failed)
        mine = [o for o in outcomes if o.group == group.name]
        wall = collect.last_done.get(group.name, wall0) - wall0
        agg = write_aggregate(folder, results, failed, cfg, timing(args.jobs, wall, mine))
        if results:
            copy_to = args.figures_to / group.name if args.figures_to is not None else None
            write_figures(agg, cfg.maze, folder, copy_to)
        aggs.append(agg)
        drawing.update(k + 1)
    drawing.close()
    top = grid_aggregate(grid, seeds, aggs, time.perf_counter() - wall0, args.jobs)
    _write_json(out / AGGREGATE_FILE, top)
    if any(agg["seeds"] for agg in aggs):
        paths = grid_headlines(top, out / GRID_STEM)
        routed = [(g.name, a) for g, a in zip(grid.groups, aggs) if a.get("routes")]
        if routed:          # the groups' routes and detours side by side
            from tamwg_mj.sweep.route_figure import ROUTES, route_shares
            paths += route_shares(routed, out / ROUTES)
        with_strategies = [g for g in top["groups"] if g.get("strategies")]
        if with_strategies:     # place against response, the groups side by side
            paths += strategy_figure([(group_label(g["setting"]), g["strategies"])
                                      for g in with_strategies], out / STRATEGY_STEM,
                                     ", ".join(sorted({g["world"] for g in with_strategies})))
        for path in paths:
            if args.figures_to is not None:
                atomic_write_bytes(args.figures_to / path.name, path.read_bytes())
    print(json.dumps({"groups": {g.name: headline(a) for g, a in zip(grid.groups, aggs)},
                      "wall_time_s": top["timing"]["wall_time_s"]}, indent=2))
    if n_failed:
        print(f"sweep: {n_failed} of {total} runs failed; each group's aggregate covers "
              f"its other seeds; after a fix, tamwg sweep --resume {out} runs them again",
              file=sys.stderr)
        return 1
    return 0
