"""``tamwg sweep``: the experiment over many seeds in parallel, aggregated with 95% intervals."""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
import time
from pathlib import Path
from typing import Any

from tamwg_mj.commands.args import count
from tamwg_mj.accel import check_backend
from tamwg_mj.config.run import FDL_BACKENDS, load_run_config
from tamwg_mj.errors import UserError
from tamwg_mj.files import atomic_write_bytes, check_target
from tamwg_mj.runner.runfolder import TEMP_NAME, RunFolder

AGGREGATE_FILE = "aggregate.json"
FIGURES = ("learning_curves.png", "world_graph_habituation.png")
_SEED_FOLDER = re.compile(r"^seed-\d{3,}$")


def is_sweep_own(name: str) -> bool:
    """Is ``name`` something a sweep writes into its folder?"""
    return name == AGGREGATE_FILE or name in FIGURES or bool(_SEED_FOLDER.match(name)) or \
        bool(TEMP_NAME.match(name))


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sweep", help="run the experiment for many seeds and aggregate",
                       description="Run the experiment once per seed, each in its own "
                       "process, into DIR/seed-NNN/; then write DIR/aggregate.json (means "
                       "over seeds with 95%% intervals) and the figures.")
    p.add_argument("--seeds", required=True, help="seeds: A-B, N or a comma list (0-19)")
    p.add_argument("--jobs", type=count(1, 1024), default=1, help="seeds run at once (default 1)")
    p.add_argument("--out", type=Path, required=True, help="sweep folder")
    p.add_argument("--config", type=Path, help="run config TOML (default: built-in defaults)")
    p.add_argument("--world", choices=("physics", "kinematic"), help="overrides the config")
    p.add_argument("--fdl-backend", choices=FDL_BACKENDS, help="overrides the config")
    p.add_argument("--force", action="store_true", help="overwrite an existing sweep folder")
    p.add_argument("--figures-to", type=Path, help="also copy the figures into this folder")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    from tamwg_mj.sweep.scheduler import parse_seeds

    seeds = parse_seeds(args.seeds)
    if args.jobs < 1:
        raise UserError(f"--jobs {args.jobs}: must be >= 1")
    cfg = load_run_config(args.config, {"world": args.world,    # config errors before spawning
                                        "fdl_backend": args.fdl_backend})
    check_backend(cfg.fdl_backend)
    if args.figures_to is not None and args.figures_to.resolve() == args.out.resolve():
        raise UserError(f"--figures-to '{args.figures_to}' is the sweep folder itself, which "
                        "holds the figures already: give another folder or drop it")
    with RunFolder(args.out, own=is_sweep_own, what="sweep") as folder:
        folder.prepare_fresh(args.force)
        if args.figures_to is not None:            # checked before any seed runs
            _check_figures_to(args.figures_to, args.force)
        return _sweep(args, seeds, cfg)


def _check_figures_to(folder: Path, force: bool) -> None:
    if folder.exists() and not folder.is_dir():
        raise UserError(f"--figures-to '{folder}' is not a folder: give a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UserError(f"cannot make --figures-to '{folder}' ({exc.strerror}): give a "
                        "writable folder") from None
    if not os.access(folder, os.W_OK):
        raise UserError(f"--figures-to '{folder}' is not writable: give a writable folder")
    for name in FIGURES:
        check_target(folder / name, "png", force, what="figure")


def _sweep(args: argparse.Namespace, seeds: list[int], cfg: Any) -> int:
    from tamwg_mj.sweep.aggregate import aggregate, read_seed
    from tamwg_mj.sweep.scheduler import SeedOutcome, run_seeds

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
    atomic_write_bytes(args.out / AGGREGATE_FILE,
                       (json.dumps(agg, indent=2, sort_keys=True) + "\n").encode())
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
        for p in paths:
            atomic_write_bytes(copy_to / p.name, p.read_bytes())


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
