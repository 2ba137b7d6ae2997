"""One seed of a sweep, in its own process: ``python -m tamwg_mj.sweep.worker``.

Writes trials.jsonl and summary.json (via the runner) and graph_habituation.json: the world
graph as it stands when the phase after habituation starts. With ``--resume`` a started run
continues from its checkpoint (``tamwg run --resume``), and the graph is the one an
uninterrupted run saves: still to come, saved before, or (resumed just at that moment) taken
from the checkpoint.
"""

from __future__ import annotations

import os

# Before numpy/opencv load: each process gets one BLAS/OpenMP thread, or on 2 cores the
# pools of parallel workers oversubscribe the CPUs and a run gets ~20x slower.
THREAD_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "LP_NUM_THREADS": "0",
              "MUJOCO_GL": "egl"}
for _key, _value in THREAD_ENV.items():   # a user's own setting (e.g. MUJOCO_GL) wins
    os.environ.setdefault(_key, _value)

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

from tamwg_mj.files import atomic_write_bytes  # noqa: E402

GRAPH_FILE = "graph_habituation.json"
PARENT_ENV = "TAMWG_SWEEP_PARENT"      # the sweep's pid: the worker dies with it
_PR_SET_PDEATHSIG = 1


def graph_snapshot(graph: Any) -> dict[str, Any]:
    """The world graph as JSON-ready data: nodes with positions and arcs."""
    nodes = []
    for node in sorted(graph.nodes.values(), key=lambda n: n.id):
        x, y = node.position
        nodes.append({
            "id": node.id, "position": [round(x, 6), round(y, 6)], "visits": node.visits,
            "arcs": [{"direction": int(d), "target": arc.target, "steps": arc.steps}
                     for d, arc in sorted(node.arcs.items())],
        })
    return {"n_nodes": len(nodes), "merges": graph.merges, "nodes": nodes}


class GraphSnapshot:
    """Hooks that save the graph when the phase after ``after_phase`` starts."""

    def __init__(self, after_phase: str | None, path: Path, expected: int | None = None) -> None:
        self.after_phase = after_phase
        self.expected = expected
        self.path = path
        self.agent: Any = None
        self.seen_after = False
        self.saved = False

    def step(self, sensed: Any, decision: Any, agent: Any) -> None:
        self.agent = agent          # the runner creates the agent; this is how we reach it

    def phase(self, name: str) -> None:
        if self.seen_after and not self.saved:
            self.save()
        self.seen_after = self.seen_after or name == self.after_phase

    def save(self) -> None:
        if self.agent is None:
            return
        data = {"phase_end": self.after_phase, "expected_wg_nodes": self.expected,
                **graph_snapshot(self.agent.WorldGraphL)}
        atomic_write_bytes(self.path, (json.dumps(data, indent=1, sort_keys=True) +
                                       "\n").encode())
        self.saved = True


def run_seed(config: Path | None, seed: int, world: str | None, out: Path,
             fdl_backend: str | None = None, settings: dict[str, Any] | None = None,
             resume: bool = False) -> None:
    """One seed's run into ``out`` (the scheduler made the folder; it holds the worker's
    log); ``resume``: continue the run the folder holds, if it holds one."""
    from tamwg_mj.config.run import load_run_config
    from tamwg_mj.api import Hooks, run_protocol
    from tamwg_mj.runner.summary import expected_nodes
    from tamwg_mj.sweep.aggregate import phase_roles

    cfg = load_run_config(config, {"seed": seed, "world": world, "fdl_backend": fdl_backend},
                          settings)
    roles = phase_roles(cfg.phase)
    snap = GraphSnapshot(roles.habituation, out / GRAPH_FILE, expected_nodes(cfg))
    resume = resume and (out / "config.toml").is_file()
    if resume and not _resume_snapshot(cfg, out, snap):
        print("tamwg-sweep-worker: the world graph after habituation was not saved before "
              "the kill; the run starts again from its first trial", flush=True)
        resume = False
    if resume:
        print(f"tamwg-sweep-worker: seed {seed} continues from its checkpoint", flush=True)
    run_protocol(cfg, out, hooks=Hooks(on_step=snap.step, on_phase=snap.phase),
                 resume=resume, force=not resume)
    if not snap.saved:
        snap.save()             # habituation was the last phase


def _resume_snapshot(cfg: Any, out: Path, snap: GraphSnapshot) -> bool:
    """Before a resumed run: where does the graph snapshot stand? The run saves it when the
    phase after habituation starts (or at its end). Resumed before that, the hooks save it;
    just then, it is the checkpoint's graph; after, the file an earlier session saved. False
    when that file is missing (the run must start again to make it)."""
    from tamwg_mj.config.dump import to_toml
    from tamwg_mj.runner.checkpoint import has_checkpoint, read_checkpoint, run_identity
    from tamwg_mj.runner.experiment import build_agent

    if not has_checkpoint(out):
        return True             # from the first trial: the hooks see every phase
    names = [p.name for p in cfg.phase]
    after = names.index(snap.after_phase) + 1 if snap.after_phase in names else len(names)
    agent = build_agent(cfg)
    state = read_checkpoint(out, agent, run_identity(to_toml(cfg, "tamwg-mj run config")))
    if state.phase_index < after:
        return True
    if state.phase_index == after and state.phase_trial == 0:
        snap.agent = agent      # the graph as the phase after habituation starts
        snap.save()
        return True
    snap.saved = snap.path.is_file() and not snap.path.is_symlink()
    return snap.saved


def main(argv: list[str] | None = None) -> int:
    from tamwg_mj.config.run import FDL_BACKENDS

    p = argparse.ArgumentParser(prog="tamwg-sweep-worker")
    p.add_argument("--seed", type=int, required=True)
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--config", type=Path)
    p.add_argument("--world", choices=("physics", "kinematic"))
    p.add_argument("--fdl-backend", choices=FDL_BACKENDS)
    p.add_argument("--set", action="append", default=[], metavar="KEY=TOML",
                   help="one config key of the grid group, its value as TOML")
    p.add_argument("--resume", action="store_true",
                   help="continue the run in --out from its checkpoint, if it holds one")
    args = p.parse_args(argv)
    from tamwg_mj.config.overrides import parse_settings
    from tamwg_mj.config.run import RunConfig
    from tamwg_mj.errors import UserError
    try:
        settings = parse_settings(RunConfig, args.set)
        run_seed(args.config, args.seed, args.world, args.out, args.fdl_backend, settings,
                 resume=args.resume)
    except UserError as exc:
        print(f"tamwg: error: {exc}", file=sys.stderr)
        return 2
    return 0


def die_with_parent(parent: int | None = None) -> None:
    """SIGKILL when the ``parent`` process dies (Linux; default: the sweep that started this
    worker, if one did), so a sweep killed with ``kill -9`` leaves no worker writing into
    its folder; gone already: exit."""
    if parent is None:
        text = os.environ.get(PARENT_ENV, "")
        if not text.isdigit():
            return
        parent = int(text)
    if sys.platform == "linux":
        import ctypes
        import signal
        try:
            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
        except (OSError, AttributeError):
            return
    if os.getppid() != parent:
        sys.exit(1)


if __name__ == "__main__":
    die_with_parent()
    sys.exit(main())
