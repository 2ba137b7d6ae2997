"""``tamwg bench``: time one full default run, stage by stage.

Prints one JSON object: wall time and the share of each stage (rendering, perception, model,
physics, recording, other), simulated seconds per wall second, the cost per decision, and the
cost of a bare model step (ideal percepts, no world).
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
                    blocks: tuple[str, ...] = ()) -> None:
        self.inner.start_trial(food_xy=food_xy, start_pose=start_pose, trial=trial,
                               blocks=blocks)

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
    agent.reset_trial((x, y))
    for i in range(50):
        agent.step(percepts[i % len(poses)], poses[i % len(poses)])
    batch = max(steps // repeats, 1)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for i in range(batch):
            agent.step(percepts[i % len(poses)], poses[i % len(poses)])
        times.append((time.perf_counter() - t0) / batch * 1e3)
        if on_batch is not None:
            on_batch(len(times))
    times.sort()
    return {"min": round(times[0], 3), "median": round(times[len(times) // 2], 3)}


def main(args: argparse.Namespace) -> int:
    from perception.compiled import kernels
    from tamwg_mj.accel import fdl_kernel
    from tamwg_mj.api import Hooks, make_world, run_protocol

    if args.model_steps < 7:
        raise UserError(f"--model-steps {args.model_steps}: must be >= 7 (seven timed batches)")
    cfg = config_from_args(args)
    # The floor's rates before the run, from a sample; the whole floor is measured after it:
    # the two tell whether the machine's speed changed while the bench ran (it does, here).
    before = _floor_rates(cfg) if cfg.world == "physics" else None
    # Start-up, timed apart from the run: the world's model, its cameras' GL context, and the
    # compiled kernels' import and caches, the model's and perception's (a sweep's forked
    # seeds inherit the kernels from their warm server; a run makes its GL context and loads
    # perception's kernels at its first percept).
    t_start = time.perf_counter()
    world = TimedWorld(make_world(cfg))
    warm_up = getattr(world.inner, "warm_up", None)
    if warm_up is not None:
        warm_up()
    fdl_kernel(cfg.fdl_backend)
    kernels()
    startup = time.perf_counter() - t_start
    rec_s = [0.0]
    recorder = None
    with tempfile.TemporaryDirectory() as tmp:
        if args.record:
            from tamwg_mj.recording.recorder import Recorder
            recorder = Recorder(cfg, Path(tmp) / "bench.rrd")

        def on_step(sensed, decision, agent):
            world.decided()
            if recorder is not None:
                t = time.perf_counter()
                recorder.step(sensed, decision, agent)
                rec_s[0] += time.perf_counter() - t

        def on_trial(rec):
            world.decided()
            if recorder is not None:
                t = time.perf_counter()
                recorder.trial(rec)
                rec_s[0] += time.perf_counter() - t
            if progress is not None:
                progress.trial(rec)     # its few microseconds count as "other"

        progress = None if args.quiet else Progress(cfg, sys.stderr)
        t0 = time.perf_counter()
        storage: dict[str, float] = {}
        hooks = Hooks(on_step=on_step, on_trial=on_trial,
                      on_phase=recorder.phase if recorder else None)
        summary = run_protocol(cfg, Path(tmp) / "run", hooks=hooks, world=world,
                               storage_s=storage)
        if recorder is not None:
            recorder.close()
        wall = time.perf_counter() - t0
        if progress is not None:
            progress.close()
    world.close()
    stages = dict(getattr(world.inner, "timer", None).seconds) if hasattr(world.inner, "timer") \
        else {}
    stages["model"] = world.model_s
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
    if cfg.world == "physics":
        out["floor"] = _floor(cfg, totals, wall, stages, before)
    if args.env is not None:
        from tamwg_mj.envs.bench import env_bench
        out["env"] = env_bench(cfg, args.env)
    print(json.dumps(out, indent=2))
    return 0


# The floor's sample before the run: about 0.4 s here (a default run's floor is about 3 s).
SAMPLE_SIM_S = 100.0
SAMPLE_RENDERS = 60
DRIFT_WARN = 0.10


def _floor_rates(cfg: RunConfig) -> tuple[float, float]:
    """Seconds per simulated second of bare physics and per set of bare renders, sampled."""
    from tamwg_mj.sim.floor import run_floor

    renders = SAMPLE_RENDERS if cfg.perception.cameras else 0
    f = run_floor(cfg.maze, cfg.robot, SAMPLE_SIM_S, renders)
    return f["physics_s"] / SAMPLE_SIM_S, f["render_s"] / renders if renders else 0.0


def _floor(cfg: RunConfig, totals: dict, wall: float, stages: dict[str, float],
           before: tuple[float, float]) -> dict[str, float | None]:
    """The run's floor measured here (sim/floor.py) after the run, and estimated from the
    sample's rates before it; the floor is their mean. The run's wall time over it, and the
    physics and render stages each over their own bare part (where the gap is)."""
    from tamwg_mj.sim.floor import run_floor

    renders = totals["decisions"] if cfg.perception.cameras else 0
    after = run_floor(cfg.maze, cfg.robot, totals["sim_time_s"], renders)
    pre_phys, pre_render = before[0] * totals["sim_time_s"], before[1] * renders
    physics = (pre_phys + after["physics_s"]) / 2
    render = (pre_render + after["render_s"]) / 2
    floor_s = physics + render
    pre_floor = pre_phys + pre_render
    drift = after["floor_s"] / pre_floor - 1.0 if pre_floor > 0 else None
    if drift is not None and abs(drift) > DRIFT_WARN:
        print(f"bench: the machine's speed changed while this ran (the floor {drift:+.0%} "
              "after the run against before it): run it again for figures to compare",
              file=sys.stderr, flush=True)

    def over(stage: float, bare: float) -> float | None:
        return round(stage / bare, 3) if bare else None

    # Four decimals: a short run's bare renders take a few ms, and three would blur the
    # ratios a reader recomputes from the printed seconds.
    return {"physics_s": round(physics, 4), "render_s": round(render, 4),
            "floor_s": round(floor_s, 4),
            "floor_before_s": round(pre_floor, 4),
            "floor_after_s": round(after["floor_s"], 4),
            "floor_drift": round(drift, 3) if drift is not None else None,
            "ratio_to_floor": over(wall, floor_s),
            "physics_stage_over_bare": over(stages.get("physics", 0.0), physics),
            "render_stage_over_bare": over(stages.get("render", 0.0), render)}


def _bare(cfg: RunConfig, args: argparse.Namespace) -> dict[str, float]:
    """The bare model step, with a progress line over its seven batches."""
    counter = None if args.quiet else Counter(7, sys.stderr, "bench: model step batches")
    try:
        return bare_model_step_ms(cfg, args.model_steps,
                                  on_batch=counter.update if counter else None)
    finally:
        if counter:
            counter.close()
