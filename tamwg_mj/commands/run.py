"""``tamwg run``: the paper's T-maze experiment (habituation, training, testing)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from tamwg_mj.commands.args import seed as seed_arg
from tamwg_mj.accel import check_backend
from tamwg_mj.config.overrides import parse_settings
from tamwg_mj.config.run import FDL_BACKENDS, RunConfig, load_run_config
from tamwg_mj.errors import UserError
from tamwg_mj.runner.progress import Progress

RUNS_DIR = Path("runs")      # the default --out: a new run-YYYYmmdd-HHMMSS folder in it


def add_run_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", type=Path, help="run config TOML (default: built-in defaults, "
                   "the same as configs/default.toml)")
    p.add_argument("--seed", type=seed_arg, help="random seed (overrides the config)")
    p.add_argument("--world", choices=("physics", "kinematic"),
                   help="physics: the MuJoCo robot (default); kinematic: the NSL-like reference")
    p.add_argument("--fdl-backend", choices=FDL_BACKENDS,
                   help="feature detector layers: numba (compiled, default) or numpy (the "
                   "reference code)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="set a config key as if the config file held it (repeatable): a TOML "
                   "value, bare words as strings (--set model.lesion=wg); `tamwg config` "
                   "lists the keys")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="run the paper's T-maze experiment",
                       description="Run the TAM-WG T-maze experiment: habituation, training "
                       "with food left, testing with food right. Writes trials.jsonl and "
                       "summary.json into --out.")
    add_run_arguments(p)
    p.add_argument("--out", type=Path, help="run folder (default: a new folder "
                   "runs/run-YYYYmmdd-HHMMSS)")
    p.add_argument("--force", action="store_true", help="overwrite an existing run folder")
    p.add_argument("--resume", type=Path, metavar="DIR",
                   help="continue the run in DIR (killed or interrupted) from its last trial")
    p.add_argument("--record", type=Path, help="write a rerun recording (.rrd) of the run")
    p.add_argument("--activity", action="store_true", default=None,
                   help="write every decision's model activity to OUT/activity/ (Parquet; the "
                   "config key activity)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=main)


def config_from_args(args: argparse.Namespace) -> RunConfig:
    """The run config from --config, --set and the flags; refuses a backend that cannot run
    here."""
    settings = parse_settings(RunConfig, getattr(args, "set", None) or [])
    flags = {"seed": args.seed, "world": args.world, "fdl_backend": args.fdl_backend,
             "activity": getattr(args, "activity", None)}
    for key in settings:
        if key in flags and flags[key] is not None:
            raise UserError(f"--set {key} and --{key.replace('_', '-')} both set it: give one")
    cfg = load_run_config(args.config, flags, settings)
    check_backend(cfg.fdl_backend)
    return cfg


def main(args: argparse.Namespace) -> int:
    from tamwg_mj.api import run_protocol
    from tamwg_mj.runner.experiment import resume_config
    from tamwg_mj.runner.runfolder import RunFolder, new_run_folder

    if args.resume is not None:
        if args.config or args.seed is not None or args.world or args.fdl_backend or \
                args.force or args.activity or args.set:
            raise UserError("--resume takes the config, seed and world from the run folder; "
                            "drop --config/--set/--seed/--world/--fdl-backend/--force/"
                            "--activity")
        if args.record is not None:
            raise UserError("--record cannot be combined with --resume (the recording would "
                            "hold only the resumed trials); record a fresh run instead")
        if not args.resume.is_dir():
            raise UserError(f"'{args.resume}' is not a run folder: give the --out folder of "
                            "the run to resume")
        args.out = args.resume
    else:
        cfg = config_from_args(args)
        if args.record is not None and cfg.mazes:   # the recording draws [maze] alone
            raise UserError("--record draws one maze, and this run also runs in "
                            f"{', '.join(f'[mazes.{n}]' for n in cfg.mazes)}: record a run "
                            "without other mazes")
    if args.out is None:           # checked, and only then a new folder
        args.out = new_run_folder(RUNS_DIR)
        print(f"tamwg: the run goes to {args.out}", file=sys.stderr, flush=True)
    # The lock comes before any look into the folder: one writer per run folder.
    with RunFolder(args.out) as folder:
        if args.resume is not None:
            cfg = resume_config(args.out)
            check_backend(cfg.fdl_backend)
        else:
            folder.prepare_fresh(args.force)
        summary = _run(args, cfg, folder, run_protocol)
    if summary.get("resumed_at_trial") == summary["totals"]["trials"]:
        print(f"tamwg: the run in '{args.out}' was already complete; summary.json rewritten",
              file=sys.stderr)
    print(json.dumps(_headline(summary), indent=2), flush=True)
    if not args.quiet:
        from tamwg_mj.sweep.table import format_rows, run_rows
        print(format_rows(run_rows(args.out, summary["seed"], cfg.phase),
                          f"tamwg: the README's figures for this run ({args.out}):"),
              file=sys.stderr)
    return 0


def _run(args: argparse.Namespace, cfg: RunConfig, folder, run_protocol) -> dict:
    from tamwg_mj.api import Hooks

    progress = None if args.quiet else Progress(cfg, sys.stderr)
    recorder = None
    if args.record is not None:
        from tamwg_mj.recording.recorder import Recorder
        recorder = Recorder(cfg, args.record, force=args.force)
    try:
        hooks = Hooks(on_trial=_chain(progress and progress.trial, recorder and recorder.trial),
                      on_step=recorder.step if recorder else None,
                      on_phase=_chain(progress and progress.phase, recorder and recorder.phase))
        return run_protocol(cfg, args.out, hooks=hooks, resume=args.resume is not None,
                            force=args.force, folder=folder)
    finally:
        if progress:
            progress.close()
        if recorder:
            recorder.close()


def _chain(*hooks):
    hooks = [h for h in hooks if h]
    if not hooks:
        return None

    def call(arg):
        for h in hooks:
            h(arg)
    return call


def _headline(summary: dict) -> dict:
    """The figures a user looks at first."""
    out = {"world": summary["world"], "seed": summary["seed"]}
    for name, ph in summary["phases"].items():
        out[name] = {k: ph[k] for k in ("trials", "correct_rate", "trials_to_criterion",
                                        "wg_nodes_end", "expected_wg_nodes")}
        if ph["probes"]["phase_trials"]:
            out[name]["probe_arm_angles_deg"] = ph["probes"]["arm_angles_deg"]
            if any(ph["probes"].get("strategies", [])):     # place / response
                out[name]["probe_strategies"] = ph["probes"]["strategies"]
    t = summary["totals"]
    out["totals"] = {k: t[k] for k in ("trials", "decisions", "timeouts", "sim_time_s",
                                       "wall_time_s", "sim_per_wall")}
    return out
