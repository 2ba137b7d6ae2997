"""Saving and loading the agent's learned state: ``.npz`` (no pickle) plus JSON.

``save_agent(agent, folder)`` writes ``folder/model.npz`` (every array: FDL weights, affordance
states, world graph, critics and actors) and ``folder/model.json`` (format version, parameters,
counters, the random generator's state), each atomically (a temporary file, then a rename).
"""

from __future__ import annotations

import dataclasses
import io
import json
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from tamwg_mj.errors import UserError
from tamwg_mj.files import atomic_write_bytes, atomic_write_with, parse_json, read_regular
from tamwg_mj.model.params import N_DIRECTIONS
from tamwg_mj.model.world_graph import Arc, Node

FORMAT_VERSION = 4
# Version 2 had no remembered rewards (planning): read as none remembered. Version 3 had no
# best reward ever remembered: read as the largest remembered now.
READABLE_VERSIONS = (2, 3, 4)
MAX_META_BYTES = 64 * 2**20          # model.json: parameters and counters, a few kB
MAX_MODEL_FILE_BYTES = 3 * 2**30     # model.npz: the config refuses models over 2 GiB


def _plain(params: Any) -> Any:
    """The parameters as JSON data (tuples as lists), as they are saved."""
    return json.loads(json.dumps(dataclasses.asdict(params)))


def _graph_arrays(agent: Any) -> dict[str, np.ndarray]:
    wg = agent.WorldGraphL
    ids = sorted(wg.nodes)
    size = wg.critic.size
    pats = np.zeros((len(ids), N_DIRECTIONS, size))
    mask = np.zeros((len(ids), N_DIRECTIONS), dtype=bool)
    arcs = []
    for k, nid in enumerate(ids):
        node = wg.nodes[nid]
        for d, p in node.patterns.items():
            pats[k, d], mask[k, d] = p, True
        for d, arc in node.arcs.items():
            arcs.append((nid, d, arc.target, arc.steps, arc.expectation))
    return {
        "wg.ids": np.array(ids, dtype=np.int64),
        "wg.patterns": pats, "wg.mask": mask,
        "wg.weights": np.array([wg.nodes[i].weights for i in ids]).reshape(len(ids), N_DIRECTIONS),
        "wg.traces": np.array([wg.nodes[i].traces for i in ids]).reshape(len(ids), N_DIRECTIONS),
        "wg.reward": np.array([wg.nodes[i].reward for i in ids], dtype=float),
        "wg.position_sum": np.array([wg.nodes[i].position_sum for i in ids]).reshape(len(ids), 2),
        "wg.visits": np.array([wg.nodes[i].visits for i in ids], dtype=np.int64),
        "wg.places": np.concatenate([wg.nodes[i].places for i in ids]).reshape(-1, 2)
        if ids else np.zeros((0, 2)),
        "wg.places_count": np.array([len(wg.nodes[i].places) for i in ids], dtype=np.int64),
        "wg.arcs": np.array(arcs, dtype=float).reshape(len(arcs), 5),
        "wg.critic": wg.critic, "wg.actor": wg.actor,
        "wg.prev_x": wg._prev_x if wg._prev_x is not None else np.zeros(0),
        # Further drives' learners (thirst), under keys of their own.
        **{k: v for d in wg.more_drives for k, v in (
            (f"wg.weights.{d}", np.array([wg.nodes[i].drive_weights[d] for i in ids])
             .reshape(len(ids), N_DIRECTIONS)),
            (f"wg.critic.{d}", wg.drive_critic[d]), (f"wg.actor.{d}", wg.drive_actor[d]),
            (f"wg.reward.{d}", np.array([wg.nodes[i].drive_reward[d] for i in ids],
                                        dtype=float)))},
    }


def agent_arrays(agent: Any) -> dict[str, np.ndarray]:
    arrays: dict[str, np.ndarray] = {}
    for layer in agent.layers:
        arrays.update(layer.state())
    arrays.update(agent.AffordancesSL.state())
    arrays.update(_graph_arrays(agent))
    arrays["drl.anchor"] = agent.DynamicRL.anchor
    return arrays


def agent_meta(agent: Any) -> dict[str, Any]:
    wg, asl = agent.WorldGraphL, agent.AffordancesSL
    return {
        "format_version": FORMAT_VERSION,
        "kind": "tamwg-mj agent",
        "params": _plain(agent.params),
        "landmarks": list(agent.landmark_names),
        "drive": agent.Drive.hunger,
        "thirst": None if agent.Thirst is None else agent.Thirst.hunger,
        "trial_step": agent.trial_step,
        "rat_last_xy": agent.Rat._last_xy,
        "asl": {"current": asl.current, "previous": asl.previous},
        "wg": {"next_id": wg.next_id, "current": wg.current, "merges": wg.merges,
               "steps_since_node": wg.steps_since_node, "prev_dir": wg._prev_dir,
               "best_reward": {("hunger" if d is None else d): r
                               for d, r in wg.best_reward.items()}},
        "rng": agent.rng.bit_generator.state,
    }


def save_agent(agent: Any, folder: str | Path) -> None:
    """Write ``model.npz`` and ``model.json`` into ``folder``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    arrays = agent_arrays(agent)
    atomic_write_with(folder / "model.npz", lambda fh: np.savez(fh, **arrays))
    atomic_write_bytes(folder / "model.json",
                       (json.dumps(agent_meta(agent), indent=1, sort_keys=True) + "\n").encode())


def read_saved(folder: str | Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Read a saved state; a missing file or another format version is a UserError."""
    folder = Path(folder)
    try:
        meta = parse_json(read_regular(folder / "model.json", MAX_META_BYTES))
        blob = read_regular(folder / "model.npz", MAX_MODEL_FILE_BYTES)
        with np.load(io.BytesIO(blob), allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except FileNotFoundError as exc:
        raise UserError(f"saved model '{exc.filename}' not found: give the folder that "
                        "holds model.npz and model.json") from None
    except (ValueError, OSError, EOFError, KeyError, zipfile.BadZipFile) as exc:
        raise UserError(f"saved model in '{folder}' is unreadable ({type(exc).__name__}: {exc}); "
                        "it may be truncated: rerun the experiment") from None
    if not isinstance(meta, dict):
        raise UserError(f"saved model in '{folder}' is damaged (model.json holds no table): "
                        "rerun the experiment")
    version = meta.get("format_version")
    if version not in READABLE_VERSIONS:
        raise UserError(f"saved model in '{folder}' has format version {version}; this tamwg-mj "
                        f"reads version {FORMAT_VERSION}: rerun the experiment to make a new one")
    return arrays, meta


# Parameters added since states were first saved whose default is exactly what the model did
# before they existed: a saved state without one ran as its default does. (Not every added
# parameter is such: wg.in_place_m's default changed what a turn in place does.)
SAME_AS_BEFORE = frozenset({("tam", "choice_transfer")})


def _filled(saved: Any, current: Any, default: Any) -> Any:
    """``saved`` with the parameters of SAME_AS_BEFORE it lacks taken from ``current`` where
    those are at their defaults."""
    if not (isinstance(saved, dict) and isinstance(current, dict) and
            isinstance(default, dict)):
        return saved
    out = {k: dict(v) if isinstance(v, dict) else v for k, v in saved.items()}
    for table, key in SAME_AS_BEFORE:
        part = out.get(table)
        now, dflt = current.get(table, {}), default.get(table, {})
        if isinstance(part, dict) and key not in part and key in now and \
                now[key] == dflt.get(key):
            part[key] = now[key]
    return out


def check_compatible(agent: Any, meta: dict[str, Any], folder: str | Path) -> None:
    """A saved state fits only an agent built with the same parameters and landmarks."""
    current = _plain(agent.params)
    saved = _filled(meta.get("params"), current, _plain(type(agent.params)()))
    if saved != current or \
            tuple(meta.get("landmarks", ())) != tuple(agent.landmark_names):
        raise UserError(f"saved model in '{folder}' was made with other model parameters "
                        "or another maze; load it with the config it was saved with")


def restore_agent(agent: Any, arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> None:
    """Put a saved state into ``agent`` (built with the same parameters)."""
    for layer in agent.layers:
        layer.load_state(arrays)
    agent.AffordancesSL.load_state(arrays)
    asl = agent.AffordancesSL
    asl.current, asl.previous = meta["asl"]["current"], meta["asl"]["previous"]
    wg = agent.WorldGraphL
    wg.nodes = {}
    ends = np.cumsum(arrays["wg.places_count"]).tolist()
    for k, nid in enumerate(arrays["wg.ids"].tolist()):
        node = Node(int(nid))
        for d in range(N_DIRECTIONS):
            if arrays["wg.mask"][k, d]:
                node.patterns[d] = np.array(arrays["wg.patterns"][k, d])
        node.weights = np.array(arrays["wg.weights"][k], dtype=float)
        node.traces = np.array(arrays["wg.traces"][k], dtype=float)
        node.drive_weights = {d: np.array(arrays[f"wg.weights.{d}"][k], dtype=float)
                              for d in wg.more_drives}
        node.reward = float(arrays["wg.reward"][k]) if "wg.reward" in arrays else 0.0
        node.drive_reward = {d: float(arrays[f"wg.reward.{d}"][k])
                             if f"wg.reward.{d}" in arrays else 0.0 for d in wg.more_drives}
        node.position_sum = np.array(arrays["wg.position_sum"][k], dtype=float)
        node.visits = int(arrays["wg.visits"][k])
        node.places = np.array(arrays["wg.places"][(ends[k - 1] if k else 0):ends[k]], dtype=float)
        wg.nodes[node.id] = node
    for src, d, target, steps, expectation in arrays["wg.arcs"].tolist():
        wg.nodes[int(src)].arcs[int(d)] = Arc(int(target), int(steps), float(expectation))
    wg.critic = np.array(arrays["wg.critic"], dtype=float)
    wg.actor = np.array(arrays["wg.actor"], dtype=float)
    wg._prev_x = np.array(arrays["wg.prev_x"]) if arrays["wg.prev_x"].size else None
    for d in wg.more_drives:
        wg.drive_critic[d] = np.array(arrays[f"wg.critic.{d}"], dtype=float)
        wg.drive_actor[d] = np.array(arrays[f"wg.actor.{d}"], dtype=float)
    g = meta["wg"]
    wg.next_id, wg.current, wg.merges = g["next_id"], g["current"], g["merges"]
    wg.steps_since_node, wg._prev_dir = g["steps_since_node"], g["prev_dir"]
    best = g.get("best_reward")
    for d in wg.best_reward:
        key = "hunger" if d is None else d
        if best is not None:
            wg.best_reward[d] = float(best[key])
        else:       # version 2 or 3: the largest remembered now
            wg.best_reward[d] = max((n.reward if d is None else n.drive_reward[d]
                                     for n in wg.nodes.values()), default=0.0)
    agent.DynamicRL.anchor = np.array(arrays["drl.anchor"], dtype=float)
    agent.Drive.hunger = float(meta["drive"])
    if agent.Thirst is not None:
        agent.Thirst.hunger = float(meta["thirst"])
    agent.trial_step = int(meta["trial_step"])
    last = meta["rat_last_xy"]
    agent.Rat._last_xy = None if last is None else (float(last[0]), float(last[1]))
    agent.rng.bit_generator.state = meta["rng"]
