"""What a sweep writes for one set of seeds (a plain sweep, or one group of a grid):
aggregate.json and the figures; and the progress lines while its seeds finish."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any, Sequence

from tamwg_mj.files import atomic_write_bytes
from tamwg_mj.runner.checkpoint import has_checkpoint
from tamwg_mj.runner.progress import Line, bar, clock, eta, eta_text
from tamwg_mj.sweep.aggregate import SeedResult, aggregate, read_seed
from tamwg_mj.sweep.names import AGGREGATE_FILE
from tamwg_mj.sweep.scheduler import SeedOutcome, Task, seed_dir


def trials_done(folder: Path) -> int:
    """Trials a running seed has finished (its trials.jsonl lines)."""
    try:
        return (folder / "trials.jsonl").read_bytes().count(b"\n")
    except OSError:
        return 0


class Collector:
    """The scheduler's ``on_done``: reads each finished seed, by group, and says so, with the
    time left; its ``tick`` keeps a live line on a terminal between seeds: runs done, running
    and left. ``plan``: each group's trials a run at most, to count the running seeds'
    progress. A resumed sweep's finished runs are ``kept`` (counted done, no time); its
    started ones count only the work still to do towards the time left."""

    def __init__(self, total: int, plan: dict[str | None, int] | None = None,
                 stream: Any = None) -> None:
        self.total = total
        self.count = 0
        self.plan = plan or {}
        self.results: dict[str | None, list[SeedResult]] = {}
        self.failed: dict[str | None, list[int]] = {}
        self.last_done: dict[str | None, float] = {}    # perf_counter of a group's last seed
        self.t0 = time.perf_counter()
        # The running seeds' share of their trials at the last tick (at most 0.95: a seed
        # whose trials are all done still writes its summary), and at the start of this
        # session (a resumed seed's trials before the kill).
        self.shares: dict[tuple[str | None, int], float] = {}
        self.start_shares: dict[tuple[str | None, int], float] = {}
        self.work = float(total)          # runs' worth of work this session
        self.worked = 0.0                 # of it, done by the runs finished this session
        self.line = Line(stream or sys.stderr, log_s=None)

    def begin(self, jobs: int, kept: Sequence[SeedOutcome] = (),
              resumed: Sequence[Task] = ()) -> None:
        """Start the clock, after taking the ``kept`` runs of a resumed sweep; ``resumed``:
        the runs that continue from a checkpoint."""
        for o in kept:
            self(o)
        self.start_shares = {(t.group, t.seed): self._share(t) for t in resumed}
        self.work = self.total - len(kept) - sum(self.start_shares.values())
        self.t0 = time.perf_counter()
        left = self.total - len(kept)
        if kept or resumed:
            ckpt = sum(has_checkpoint(seed_dir(t.out, t.seed)) for t in resumed)
            print(f"sweep: resuming: {len(kept)} of {self.total} runs finished before (kept), "
                  f"{ckpt} continue from their checkpoint, {left - ckpt} start",
                  file=sys.stderr, flush=True)
        if not left:
            print("sweep: every run had finished: the aggregate and figures are written again",
                  file=sys.stderr, flush=True)
            return
        print(f"sweep: {left} runs{' to go' if kept else ''}, {min(jobs, left)} at a time",
              file=sys.stderr, flush=True)

    def _share(self, t: Task) -> float:
        return min(0.95, trials_done(seed_dir(t.out, t.seed)) / max(self.plan.get(t.group, 0), 1))

    def _gain(self, key: tuple[str | None, int], share: float) -> float:
        return max(0.0, share - self.start_shares.get(key, 0.0))

    def eta(self) -> float | None:
        done = self.worked + sum(self._gain(k, s) for k, s in self.shares.items())
        return eta(done, self.work - done, time.perf_counter() - self.t0)

    def tick(self, running: Sequence[Task]) -> None:
        """Between seeds: the share of their trials the running seeds have done."""
        self.shares = {(t.group, t.seed): self._share(t) for t in running}
        done = self.count + sum(self.shares.values())
        left = self.total - self.count - len(running)
        self.line.show(f"sweep: {bar(done / max(self.total, 1))} {self.count}/{self.total} "
                       f"runs done, {len(running)} running, {left} left "
                       f"{clock(time.perf_counter() - self.t0)} {eta_text(self.eta())}")

    def close(self) -> None:
        self.line.clear()

    def __call__(self, o: SeedOutcome) -> None:
        self.line.clear()
        self.count += 1
        self.shares.pop((o.group, o.seed), None)
        if not o.kept:
            self.worked += 1.0 - self.start_shares.get((o.group, o.seed), 0.0)
        self.last_done[o.group] = time.perf_counter()
        results = self.results.setdefault(o.group, [])
        failed = self.failed.setdefault(o.group, [])
        what = f"{o.group} seed {o.seed}" if o.group else f"seed {o.seed}"
        if o.ok:
            try:
                results.append(read_seed(o.seed, o.folder))
            except (OSError, ValueError) as exc:
                failed.append(o.seed)
                print(f"sweep: {what}: FAILED, outputs unreadable ({exc})", file=sys.stderr)
                return
            if o.kept:
                return
            print(f"sweep: [{self.count}/{self.total}] {what} done in {o.wall_time_s:.1f}s"
                  f" {brief(results[-1].summary)} {eta_text(self.eta())}", file=sys.stderr,
                  flush=True)
        else:
            failed.append(o.seed)
            print(f"sweep: [{self.count}/{self.total}] {what} FAILED (exit {o.returncode}); "
                  f"log {o.folder / 'worker.log'}:\n{indent(o.log_tail())}",
                  file=sys.stderr, flush=True)


def write_aggregate(out: Path, results: Sequence[SeedResult], failed: Sequence[int], cfg: Any,
                    timing: dict[str, Any]) -> dict[str, Any]:
    """``out/aggregate.json`` of these seeds (with ``timing``); returns it."""
    agg = aggregate(results, cfg.phase, cfg.world, failed,
                    routes=tuple(r.name for r in cfg.maze.routes))
    agg["timing"] = timing
    atomic_write_bytes(out / AGGREGATE_FILE,
                       (json.dumps(agg, indent=2, sort_keys=True) + "\n").encode())
    return agg


def timing(jobs: int, wall_time_s: float, outcomes: Sequence[SeedOutcome]) -> dict[str, Any]:
    return {"jobs": jobs, "wall_time_s": round(wall_time_s, 3),
            "seed_wall_time_s": {str(o.seed): round(o.wall_time_s, 3) for o in outcomes}}


def write_figures(agg: dict[str, Any], maze: Any, out: Path, copy_to: Path | None) -> None:
    """Every figure of these seeds into ``out``, PNG and PDF (and copies into ``copy_to``)."""
    from tamwg_mj.sweep import figures as f
    from tamwg_mj.sweep.graph_figure import read_graph, world_graph
    from tamwg_mj.sweep.scheduler import seed_dir
    from tamwg_mj.sweep.worker import GRAPH_FILE

    paths = f.learning_curves(agg, out / f.CURVES)
    paths += f.choices_raster(agg, out / f.RASTER)
    if any(agg["trials_to_criterion"].values()):
        paths += f.criterion_histogram(agg, out / f.CRITERION)
    if agg.get("probes"):
        paths += f.probe_angles(agg, out / f.PROBES)
    if agg.get("routes"):
        from tamwg_mj.sweep.route_figure import ROUTES, route_shares
        paths += route_shares([("", agg)], out / ROUTES)
    if agg.get("drives"):
        from tamwg_mj.sweep.drives_figure import DRIVES, drive_sessions
        paths += drive_sessions(agg, out / DRIVES)
    if agg.get("strategies"):
        from tamwg_mj.sweep.strategy_figure import STRATEGY_STEM, strategy_figure
        paths += strategy_figure([("all seeds", agg["strategies"])], out / STRATEGY_STEM,
                                 agg["world"])
    graphs = [(s, read_graph(seed_dir(out, s) / GRAPH_FILE)) for s in agg["seeds"]]
    graphs = [(s, g) for s, g in graphs if g is not None]
    if graphs:
        seed, first = graphs[0]
        paths += world_graph(first, maze, out / "world_graph_habituation", seed=seed,
                             others=[g for _, g in graphs])
    if copy_to is not None:
        copy_to.mkdir(exist_ok=True)
        for p in paths:
            atomic_write_bytes(copy_to / p.name, p.read_bytes())


def brief(summary: dict[str, Any]) -> str:
    parts = [f"{name}={ph['correct_rate']:.2f}" for name, ph in summary["phases"].items()
             if ph.get("correct_rate") is not None]
    first = next(iter(summary["phases"].values()), {})
    return f"nodes={first.get('wg_nodes_end')} correct: " + " ".join(parts)


def indent(text: str) -> str:
    return "\n".join("    " + line for line in text.splitlines()) or "    (empty log)"


def headline(agg: dict[str, Any]) -> dict[str, Any]:
    """What the sweep prints: the figures a user looks at first."""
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
