"""``tamwg bench``: time one full default run, stage by stage.

Prints one JSON object: wall time and the share of each stage (rendering, perception, model,
physics, recording, other), simulated seconds per wall second, the cost per decision, the
cost of a bare model step (ideal percepts, no world) and, for the physics world, the run over
its floor (bench_floor.py).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path
from typing import Callable

from perception.compass import heading_vector
from tamwg_mj.commands.args import count
from tamwg_mj.commands.bench_floor import FloorSlices
from tamwg_mj.commands.run import add_run_arguments, config_from_args
from tamwg_mj.config.run import RunConfig
from tamwg_mj.errors import UserError
from tamwg_mj.model.agent import Decision
from tamwg_mj.runner.progress import Counter, Progress
from tamwg_mj.worlds.base import ActResult, Sensed, TrialWorld


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bench", help="time one full default run, stage by stage",
                       description="Time one full run (default config unless --config) and "
                       "print each stage's share of the wall time as JSON.")
    add_run_arguments(p)
    p.add_argument("--record", action="store_true", help="also record (to a temporary .rrd)")
    p.add_argument("--model-steps", type=count(1, 10_000_000), default=1400,
                   help="bare model steps to time, in 7 batches (default 1400)")
    p.add_argument("--env", type=count(1, 10_000_000), nargs="?", const=20_000, default=None,
                   metavar="STEPS", help="also time the environments (tamwg_mj.envs): TAM-WG "
                   "through the pixel environment over the protocol, and STEPS (default "
                   "20000) percept-only kinematic steps")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=main)


class TimedWorld:
    """Wraps a world: the time between a sense() and the next act() is the model's."""

    def __init__(self, world: TrialWorld) -> None:
        self.inner = world
        self.model_s = 0.0
        self._sensed_at: float | None = None

    def start_trial(self, *, food_xy: tuple[float, float] | None,
                    start_pose: tuple[float, float, float], trial: int,
                    water_xy: tuple[float, float] | None = None,
                    blocks: tuple[str, ...] = ()) -> None:
        self.inner.start_trial(food_xy=food_xy, start_pose=start_pose, trial=trial,
                               water_xy=water_xy, blocks=blocks)

    def sense(self) -> Sensed:
        s = self.inner.sense()
        self._sensed_at = time.perf_counter()
        return s

    def decided(self) -> None:
        if self._sensed_at is not None:
            self.model_s += time.perf_counter() - self._sensed_at
            self._sensed_at = None

    def act(self, decision: Decision) -> ActResult:
        self.decided()
        return self.inner.act(decision)

    def close(self) -> None:
        self.inner.close()


def bare_model_step_ms(cfg: RunConfig, steps: int, repeats: int = 7,
                       on_batch: Callable[[int], None] | None = None) -> dict[str, float]:
    """Milliseconds per model step on ideal percepts along the start corridor.

    Timed in ``repeats`` batches; the minimum is the step's own cost (what timeit reports),
    the median shows what the machine's other load adds.
    """
    from tamwg_mj.geometry import ideal_percept
    from tamwg_mj.api import make_agent as build_agent

    agent = build_agent(cfg)
    x, y, h = cfg.maze.start_pose
    ux, uy = heading_vector(h)
    poses = [(x + 0.5 * k * ux, y + 0.5 * k * uy, h) for k in range(4)]
    poses = [p for p in poses if cfg.maze.layout_maze.inside(p[0], p[1])] or poses[:1]
    percepts = [ideal_percept(cfg.maze, p, None) for p in poses]

    def step(i: int) -> None:
        # The walk starts again from the start as a new trial: a jump back to it within one
        # trial made the model look again (a cheaper step) on every fourth step.
        if i % len(poses) == 0:
            agent.reset_trial((x, y))
        agent.step(percepts[i % len(poses)], poses[i % len(poses)])

    for i in range(50):
        step(i)
    batch = max(steps // repeats, 1)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for i in range(batch):
            step(i)
        times.append((time.perf_counter() - t0) / batch * 1e3)
        if on_batch is not None:
            on_batch(len(times))
    times.sort()
    return {"min": round(times[0], 3), "median": round(times[len(times) // 2], 3)}


def main(args: argparse.Namespace) -> int:
    from perception.compiled import kernels
    from tamwg_mj.accel import fdl_kernel
    from tamwg_mj.api import Hooks, make_world, run_protocol
    from tamwg_mj.config.mazeset import maze_named, used_mazes

    if args.model_steps < 7:
        raise UserError(f"--model-steps {args.model_steps}: must be >= 7 (seven timed batches)")
    cfg = config_from_args(args)
    # The floor, in slices beside the run's trials (bench_floor.py): worlds of its own, made
    # before the run's start-up is timed.
    slices = FloorSlices(cfg) if cfg.world == "physics" else None
    # Start-up, timed apart from the run: each maze's world (a probe maze's too) with its
    # model and its cameras' GL context, and the compiled kernels' import and caches, the
    # model's and perception's (a sweep's forked seeds inherit the kernels from their warm
    # server; a run makes a world at its maze's first trial, a GL context and perception's
    # kernels at its first percept).
    worlds: dict[str, TimedWorld] = {}
    try:
        t_start = time.perf_counter()
        for name in used_mazes(cfg):
            worlds[name] = TimedWorld(make_world(cfg, maze_named(cfg, name)))
            warm_up = getattr(worlds[name].inner, "warm_up", None)
            if warm_up is not None:
                warm_up()
        fdl_kernel(cfg.fdl_backend)
        kernels()
        # What a sweep's forked seed inherits from its warm server: the drive loops' compiled
        # code, the config writer's comments (sweep/warm.py).
        import tamwg_mj.sweep.warm  # noqa: F401
        startup = time.perf_counter() - t_start
        rec_s = [0.0]
        recorder = None
        with tempfile.TemporaryDirectory() as tmp:
            if args.record:
                from tamwg_mj.recording.recorder import Recorder
                recorder = Recorder(cfg, Path(tmp) / "bench.rrd")

            def decided() -> None:
                for w in worlds.values():
                    w.decided()

            def on_step(sensed, decision, agent):
                decided()
                if recorder is not None:
                    t = time.perf_counter()
                    recorder.step(sensed, decision, agent)
                    rec_s[0] += time.perf_counter() - t

            def on_trial(rec):
                decided()
                if recorder is not None:
                    t = time.perf_counter()
                    recorder.trial(rec)
                    rec_s[0] += time.perf_counter() - t
                if progress is not None:
                    progress.trial(rec)     # its few microseconds count as "other"
                if slices is not None:
                    slices.trial(rec.sim_time_s, rec.decisions, rec.maze)

            progress = None if args.quiet else Progress(cfg, sys.stderr)
            t0 = time.perf_counter()
            if slices is not None:
                slices.start()
            storage: dict[str, float] = {}
            hooks = Hooks(on_step=on_step, on_trial=on_trial,
                          on_phase=recorder.phase if recorder else None)
            # Checkpoints fall due on the run's own time, as in a run without the bench.
            clock = slices.run_clock if slices is not None else time.perf_counter
            summary = run_protocol(cfg, Path(tmp) / "run", hooks=hooks, world=worlds,
                                   storage_s=storage, clock=clock)
            if recorder is not None:
                recorder.close()
            # The floor's slices ran between the trials: their time is not the run's.
            wall = time.perf_counter() - t0 - (slices.spent_s if slices is not None else 0.0)
            if progress is not None:
                progress.close()
    finally:
        # (a run that raised leaves no GL context behind either)
        for w in worlds.values():
            w.close()
        if slices is not None:
            slices.close()
    # Each maze's world keeps its own stage times: the run's are their sums.
    stages: dict[str, float] = {}
    for w in worlds.values():
        for stage, seconds in getattr(w.inner, "timer", None).seconds.items() \
                if hasattr(w.inner, "timer") else ():
            stages[stage] = stages.get(stage, 0.0) + seconds
    stages["model"] = sum(w.model_s for w in worlds.values())
    stages["recording"] = rec_s[0]
    stages["other"] = max(0.0, wall - sum(stages.values()))
    totals = summary["totals"]
    out = {
        "world": cfg.world, "fdl_backend": cfg.fdl_backend,
        "control_backend": cfg.control_backend, "seed": cfg.seed,
        "trials": totals["trials"],
        "decisions": totals["decisions"], "startup_s": round(startup, 3),
        "wall_time_s": round(wall, 3),
        "sim_time_s": totals["sim_time_s"],
        "sim_s_per_wall_s": round(totals["sim_time_s"] / wall, 2),
        "ms_per_decision": round(wall / max(totals["decisions"], 1) * 1e3, 3),
        "stage_seconds": {k: round(v, 4) for k, v in stages.items()},
        "stage_share": {k: round(v / wall, 3) for k, v in stages.items()},
        # Part of "other": the trial lines (written and flushed) and the checkpoints (with the
        # lines' fsync before each).
        "other_storage_s": {k: round(v, 3) for k, v in sorted(storage.items())},
        "storage_ms_per_trial": round(sum(storage.values()) / max(totals["trials"], 1) * 1e3, 2),
        "bare_model_step_ms": _bare(cfg, args),
        "testing_correct_rate": summary["phases"].get("testing", {}).get("correct_rate"),
    }
    if slices is not None:
        out["floor"] = slices.report(wall, stages)
    if args.env is not None:
        from tamwg_mj.envs.bench import env_bench
        out["env"] = env_bench(cfg, args.env)
    print(json.dumps(out, indent=2))
    return 0


def _bare(cfg: RunConfig, args: argparse.Namespace) -> dict[str, float]:
    """The bare model step, with a progress line over its seven batches."""
    counter = None if args.quiet else Counter(7, sys.stderr, "bench: model step batches")
    try:
        return bare_model_step_ms(cfg, args.model_steps,
                                  on_batch=counter.update if counter else None)
    finally:
        if counter:
            counter.close()
