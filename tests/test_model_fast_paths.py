"""The model's cached and batched paths give bit for bit what the plain code they replace
gives (the plain code is written out here as the reference)."""

import numpy as np
import pytest

from tamwg_mj.model.affordances_sl import AffordancesSL
from tamwg_mj.model.fdl import similarities, similarity
from tamwg_mj.model.motivation import allowed_cells, option_cells
from tamwg_mj.model.params import N_CELLS, SchemaParams, TAMParams, WGParams
from tamwg_mj.model.schemas import LandmarksPS, WallsPS, gaussian, turn_bumps, unit_field
from tamwg_mj.model.world_graph import Node, WorldGraphL

TURN_SETS = [(), (0,), (90, -90), (-135, -45, 0, 45, 90, 135, 180), (180,), (45, 180)]


@pytest.mark.parametrize("turns", TURN_SETS)
@pytest.mark.parametrize("sigma", [2.0, 3.7])
def test_unit_field_is_the_clipped_bumps_and_a_fresh_array(turns, sigma) -> None:
    ref = np.clip(turn_bumps(list(turns), [1.0] * len(turns), sigma), 0.0, 1.0)
    got = unit_field(list(turns), sigma)
    assert got.tobytes() == ref.tobytes()
    got[:] = 7.0                                 # the caller's own: the cache is untouched
    assert unit_field(turns, sigma).tobytes() == ref.tobytes()


@pytest.mark.parametrize("turns", [t for t in TURN_SETS if t])
def test_allowed_cells_is_the_loop(turns) -> None:
    ref = np.zeros(N_CELLS, dtype=bool)
    for t in turns:
        for c in option_cells(t):
            ref[max(c - 2, 0): c + 3] = True
    assert np.array_equal(allowed_cells(turns), ref)


def test_walls_ps_is_one_minus_the_clip() -> None:
    x = np.random.default_rng(0).uniform(-0.5, 1.5, N_CELLS)
    assert WallsPS()(x).tobytes() == (1.0 - np.clip(x, 0.0, 1.0)).tobytes()


def test_landmarks_ps_rows_are_each_landmarks_two_gaussians() -> None:
    lps = LandmarksPS(SchemaParams(), ("a", "b", "c"))
    rng = np.random.default_rng(1)
    for _ in range(200):
        seen = {n: (float(rng.uniform(-180, 180)), float(rng.uniform(-0.5, 6.0)))
                for n in ("a", "b", "c") if rng.random() < 0.7}
        seen.update({"a": (-179.9, 0.0)} if rng.random() < 0.1 else {})   # halves overlap
        got = lps(seen)
        for k, name in enumerate(lps.names):
            ref = np.zeros(2 * N_CELLS)
            if name in seen:
                ca, cd = lps.centres(*seen[name])
                ref = gaussian(lps._cells, ca, lps.sigma) + gaussian(lps._cells, cd, lps.sigma)
            assert got[k].tobytes() == ref.tobytes()


def test_similarities_with_kept_totals_and_empty_rows() -> None:
    rng = np.random.default_rng(2)
    stored = rng.random((6, 400)) * (rng.random((6, 400)) < 0.3)
    stored[3] = 0.0
    x = rng.random(400)
    ref = np.array([similarity(x, row) for row in stored])
    assert similarities(x, stored).tobytes() == ref.tobytes()
    assert similarities(x, stored, stored.sum(axis=1)).tobytes() == ref.tobytes()
    full = stored[[0, 1, 2, 4, 5]]
    assert similarities(x, full).tobytes() == \
        np.array([similarity(x, row) for row in full]).tobytes()


def test_affordances_sl_keeps_its_pattern_sums() -> None:
    asl = AffordancesSL(TAMParams(), 400)
    rng = np.random.default_rng(3)
    base = [rng.random(400) * (rng.random(400) < 0.25) for _ in range(4)]
    for _ in range(40):
        x = base[rng.integers(4)] * rng.uniform(0.9, 1.1, 400)
        asl.recognise(x)
        assert asl._totals.tobytes() == asl.patterns.sum(axis=1).tobytes()
    asl.load_state(asl.state() | {"asl.patterns": asl.patterns + 1.0})
    asl.recognise(base[0])                       # another array: summed afresh
    assert asl._totals.tobytes() == asl.patterns.sum(axis=1).tobytes()


def test_node_similarity_follows_its_patterns() -> None:
    rng = np.random.default_rng(4)
    node, x = Node(0), rng.random(400)
    for _ in range(3):
        node.patterns[2] = rng.random(400)
        assert node.similarity(x, 2) == similarity(x, node.patterns[2])


def _reference_reinforce(wg: WorldGraphL, r: float, pcl: np.ndarray,
                         more: dict[str, float]) -> float:
    """WorldGraphL.reinforce as it was, node by node."""
    p = wg.p
    x = pcl / max(float(pcl.sum()), 1e-12)
    out = None
    for drive, rr in [(None, r), *more.items()]:
        critic = wg.critic if drive is None else wg.drive_critic[drive]
        actor = wg.actor if drive is None else wg.drive_actor[drive]
        future = 0.0 if rr < 0 else p.gamma * float(critic @ x)
        delta = rr + future - float(critic @ wg._prev_x)
        norm = max(float(wg._prev_x @ wg._prev_x), 1e-12) if p.normalised else 1.0
        critic += p.critic_rate * delta * wg._prev_x / norm
        if wg._prev_dir is not None:
            actor[wg._prev_dir] += p.actor_rate * delta * wg._prev_x / norm
        for node in wg.nodes.values():
            w = node.weights if drive is None else node.drive_weights[drive]
            w += p.node_rate * delta * node.traces
            np.clip(w, -p.weight_limit, p.weight_limit, out=w)
        out = delta if out is None else out
    for node in wg.nodes.values():
        node.traces *= p.trace_decay
    return float(out)


def _state(wg: WorldGraphL) -> bytes:
    parts = [wg.critic, wg.actor, *wg.drive_critic.values(), *wg.drive_actor.values()]
    for node in wg.nodes.values():
        parts += [node.weights, node.traces, *node.drive_weights.values()]
    return b"".join(a.tobytes() for a in parts)


def test_world_graph_reinforce_is_the_node_by_node_update() -> None:
    rng = np.random.default_rng(5)
    graphs = [WorldGraphL(WGParams(weight_limit=0.05), 50, ("thirst",)) for _ in range(2)]
    pats = [rng.random(50) * (rng.random(50) < 0.4) for _ in range(6)]
    for step in range(80):
        k, d = int(rng.integers(6)), int(rng.integers(8))
        r, rt = float(rng.uniform(-0.2, 1.0)), float(rng.uniform(-0.2, 1.0))
        deltas = []
        for g, wg in enumerate(graphs):
            pcl = pats[k]
            delta = wg.reinforce(r, pcl, {"thirst": rt}) if g == 0 or wg._prev_x is None \
                else _reference_reinforce(wg, r, pcl, {"thirst": rt})
            deltas.append(delta)
            wg.update(pcl, d, bool(step % 3 == 0), (0.3 * k, 0.0))
            wg.mark(d, pcl)
        assert deltas[0] == deltas[1]
        assert _state(graphs[0]) == _state(graphs[1])
    assert len(graphs[0].nodes) > 1
