"""``tamwg sweep``: the experiment over many seeds in parallel, aggregated with 95% intervals."""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import time
from pathlib import Path
from typing import Any

from tamwg_mj.accel import check_backend
from tamwg_mj.commands.run import prepare_out_dir
from tamwg_mj.config.run import FDL_BACKENDS, load_run_config
from tamwg_mj.errors import UserError

AGGREGATE_FILE = "aggregate.json"


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sweep", help="run the experiment for many seeds and aggregate",
                       description="Run the experiment once per seed, each in its own "
                       "process, into DIR/seed-NNN/; then write DIR/aggregate.json (means "
                       "over seeds with 95%% intervals) and the figures.")
    p.add_argument("--seeds", required=True, help="seeds: A-B, N or a comma list (0-19)")
    p.add_argument("--jobs", type=int, default=1, help="seeds run at once (default 1)")
    p.add_argument("--out", type=Path, required=True, help="sweep folder")
    p.add_argument("--config", type=Path, help="run config TOML (default: built-in defaults)")
    p.add_argument("--world", choices=("physics", "kinematic"), help="overrides the config")
    p.add_argument("--fdl-backend", choices=FDL_BACKENDS, help="overrides the config")
    p.add_argument("--force", action="store_true", help="overwrite an existing sweep folder")
    p.add_argument("--figures-to", type=Path, help="also copy the figures into this folder")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    from tamwg_mj.sweep.aggregate import aggregate, read_seed
    from tamwg_mj.sweep.scheduler import SeedOutcome, parse_seeds, run_seeds

    seeds = parse_seeds(args.seeds)
    if args.jobs < 1:
        raise UserError(f"--jobs {args.jobs}: must be >= 1")
    cfg = load_run_config(args.config, {"world": args.world,    # config errors before spawning
                                        "fdl_backend": args.fdl_backend})
    check_backend(cfg.fdl_backend)
    prepare_out_dir(args.out, args.force)
    if args.figures_to is not None:
        prepare_out_dir(args.figures_to, force=True)    # writable, checked before any seed runs
    wall0 = time.perf_counter()
    results, failed = [], []

    def done(o: SeedOutcome) -> None:
        n_done = len(results) + len(failed) + 1
        if o.ok:
            try:
                results.append(read_seed(o.seed, o.folder))
            except (OSError, ValueError) as exc:
                failed.append(o.seed)
                print(f"sweep: seed {o.seed}: FAILED, outputs unreadable ({exc})", file=sys.stderr)
                return
            print(f"sweep: [{n_done}/{len(seeds)}] seed {o.seed} done in {o.wall_time_s:.1f}s"
                  f" {_brief(results[-1].summary)}", file=sys.stderr, flush=True)
        else:
            failed.append(o.seed)
            print(f"sweep: [{n_done}/{len(seeds)}] seed {o.seed} FAILED (exit {o.returncode}); "
                  f"log {o.folder / 'worker.log'}:\n{_indent(o.log_tail())}",
                  file=sys.stderr, flush=True)

    outcomes = run_seeds(seeds, args.jobs, args.out, config=args.config, world=args.world,
                         fdl_backend=args.fdl_backend, on_done=done)
    agg = aggregate(results, cfg.phase, cfg.world, failed)
    agg["timing"] = {"jobs": args.jobs, "wall_time_s": round(time.perf_counter() - wall0, 3),
                     "seed_wall_time_s": {str(o.seed): round(o.wall_time_s, 3)
                                          for o in outcomes}}
    (args.out / AGGREGATE_FILE).write_text(json.dumps(agg, indent=2, sort_keys=True) + "\n")
    if results:
        _figures(agg, cfg.maze, args.out, args.figures_to)
    print(json.dumps(_headline(agg), indent=2))
    if failed:
        print(f"sweep: {len(failed)} of {len(seeds)} seeds failed: {sorted(failed)}; the "
              f"aggregate covers the other {len(results)}", file=sys.stderr)
        return 1
    return 0


def _figures(agg: dict[str, Any], maze: Any, out: Path, copy_to: Path | None) -> None:
    from tamwg_mj.sweep.figures import learning_curves, read_graph, world_graph
    from tamwg_mj.sweep.scheduler import seed_dir
    from tamwg_mj.sweep.worker import GRAPH_FILE

    paths = [learning_curves(agg, out / "learning_curves.png")]
    graphs = [(s, read_graph(seed_dir(out, s) / GRAPH_FILE)) for s in agg["seeds"]]
    graphs = [(s, g) for s, g in graphs if g is not None]
    if graphs:
        seed, first = graphs[0]
        paths.append(world_graph(first, maze, out / "world_graph_habituation.png", seed=seed,
                                 others=[g for _, g in graphs]))
    if copy_to is not None:
        copy_to.mkdir(parents=True, exist_ok=True)
        for p in paths:
            shutil.copy2(p, copy_to / p.name)


def _brief(summary: dict[str, Any]) -> str:
    parts = [f"{name}={ph['correct_rate']:.2f}" for name, ph in summary["phases"].items()
             if ph.get("correct_rate") is not None]
    first = next(iter(summary["phases"].values()), {})
    return f"nodes={first.get('wg_nodes_end')} correct: " + " ".join(parts)


def _indent(text: str) -> str:
    return "\n".join("    " + line for line in text.splitlines()) or "    (empty log)"


def _headline(agg: dict[str, Any]) -> dict[str, Any]:
    keys = ("habituation_expected_nodes_rate", "training_last5_correct",
            "testing_first3_trained", "testing_21_30_correct")
    out: dict[str, Any] = {"world": agg["world"], "seeds": len(agg["seeds"]),
                           "failed_seeds": agg["failed_seeds"],
                           "habituation_wg_nodes": agg["habituation_wg_nodes"],
                           "expected_wg_nodes": sorted(set(v for v in agg["expected_wg_nodes"]
                                                           if v is not None))}
    out.update({k: {f: agg[k][f] for f in ("mean", "ci95", "n")} for k in keys})
    out["wall_time_s"] = agg["timing"]["wall_time_s"]
    return out
