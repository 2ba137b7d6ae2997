"""Saving and loading the agent (tamwg_mj/model/state_io.py): every part of the learned state
comes back exactly, and each bad folder is one UserError that says what is wrong.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from perception.percept import Percept
from tamwg_mj.errors import UserError
from tamwg_mj.model.agent import TamWgAgent
from tamwg_mj.model.params import ModelParams, WGParams

BOUNDS = (-1.75, 1.75, 0.0, 2.5)
NAMES = ("red", "blue")


def _trained(seed: int = 3) -> TamWgAgent:
    """An agent with several nodes, arcs, traces, a critic and a mid-trial position."""
    agent = TamWgAgent(ModelParams(), NAMES, BOUNDS, seed)
    agent.reset_trial((0.0, 0.25))
    views = [(0.0, 180.0), (0.0, 180.0), (90.0, -90.0, 180.0), (0.0, 180.0)]
    for k, turns in enumerate(views):
        agent.step(Percept(openings_deg=turns, opening_clearance_m=(2.0,) * len(turns)),
                   (0.0, 0.25 + 0.5 * k, 90.0))
    wg = agent.WorldGraphL
    wg.nodes[0].places = np.vstack([wg.nodes[0].places, [[0.3, 0.4]]])
    wg.nodes[0].weights[1] = 0.25
    return agent


def _graph(agent: TamWgAgent) -> list[tuple]:
    out = []
    for nid, n in sorted(agent.WorldGraphL.nodes.items()):
        arcs = sorted((d, a.target, a.steps, a.expectation) for d, a in n.arcs.items())
        pats = sorted((d, p.tolist()) for d, p in n.patterns.items())
        out.append((nid, pats, n.weights.tolist(), n.traces.tolist(), n.position_sum.tolist(),
                    n.visits, n.places.tolist(), arcs))
    return out


def test_every_part_of_the_state_comes_back(tmp_path: Path) -> None:
    a = _trained()
    assert a.WorldGraphL.n_nodes >= 2 and a.WorldGraphL.n_arcs >= 1
    a.save(tmp_path)
    b = TamWgAgent(ModelParams(), NAMES, BOUNDS, 99)
    b.load(tmp_path)
    assert _graph(b) == _graph(a)
    wa, wb = a.WorldGraphL, b.WorldGraphL
    for name in ("critic", "actor", "_prev_x"):
        assert np.array_equal(getattr(wa, name), getattr(wb, name)), name
    assert (wb.next_id, wb.current, wb.merges, wb.steps_since_node, wb._prev_dir) == \
        (wa.next_id, wa.current, wa.merges, wa.steps_since_node, wa._prev_dir)
    sa, sb = a.AffordancesSL, b.AffordancesSL
    assert (sb.current, sb.previous) == (sa.current, sa.previous)
    for key, value in sa.state().items():
        assert np.array_equal(sb.state()[key], value), key
    for la, lb in zip(a.layers, b.layers):
        assert np.array_equal(la.w, lb.w) and np.array_equal(la.colsum, lb.colsum), la.name
    assert np.array_equal(a.DynamicRL.anchor, b.DynamicRL.anchor)
    assert (b.Drive.hunger, b.trial_step, b.Rat._last_xy) == \
        (a.Drive.hunger, a.trial_step, a.Rat._last_xy)
    assert b.rng.random() == a.rng.random()


def test_a_fresh_agent_round_trips_with_no_graph(tmp_path: Path) -> None:
    a = TamWgAgent(ModelParams(), NAMES, BOUNDS, 1)
    a.save(tmp_path)
    b = TamWgAgent(ModelParams(), NAMES, BOUNDS, 2)
    b.load(tmp_path)
    assert b.WorldGraphL.n_nodes == 0 and b.WorldGraphL._prev_x is None
    assert b.Rat._last_xy is None and b.trial_step == 0


def test_the_meta_file_names_its_kind_and_version(tmp_path: Path) -> None:
    _trained().save(tmp_path)
    with np.load(tmp_path / "model.npz") as data:       # arrays named by their paper module
        assert {"PathIntFDL.weights", "PlaceCellL.colsum", "LandmarksFDL2.weights",
                "asl.actors", "wg.critic", "drl.anchor"} <= set(data.files)
    meta = json.loads((tmp_path / "model.json").read_text())
    assert meta["format_version"] == 4 and meta["kind"] == "tamwg-mj agent"
    assert meta["landmarks"] == list(NAMES) and meta["params"]["lesion"] == "none"


def _saved(tmp_path: Path) -> Path:
    _trained().save(tmp_path)
    return tmp_path


def test_a_missing_folder_says_which_file(tmp_path: Path) -> None:
    agent = TamWgAgent(ModelParams(), NAMES, BOUNDS, 0)
    with pytest.raises(UserError, match="model.json' not found: give the folder that holds "
                       "model.npz and model.json"):
        agent.load(tmp_path / "nowhere")


def test_a_truncated_model_is_unreadable(tmp_path: Path) -> None:
    folder = _saved(tmp_path)
    blob = (folder / "model.npz").read_bytes()
    (folder / "model.npz").write_bytes(blob[: len(blob) // 2])
    with pytest.raises(UserError, match="unreadable .*rerun the experiment"):
        TamWgAgent(ModelParams(), NAMES, BOUNDS, 0).load(folder)


def test_a_meta_file_without_a_table_is_damaged(tmp_path: Path) -> None:
    folder = _saved(tmp_path)
    (folder / "model.json").write_text("[1, 2]\n")
    with pytest.raises(UserError, match="damaged"):
        TamWgAgent(ModelParams(), NAMES, BOUNDS, 0).load(folder)


def test_another_format_version_is_refused(tmp_path: Path) -> None:
    folder = _saved(tmp_path)
    meta = json.loads((folder / "model.json").read_text())
    meta["format_version"] = 1
    (folder / "model.json").write_text(json.dumps(meta))
    with pytest.raises(UserError, match="format version 1; this tamwg-mj reads version 4"):
        TamWgAgent(ModelParams(), NAMES, BOUNDS, 0).load(folder)


@pytest.mark.parametrize("value, loads", [(False, True), (True, False)])
def test_a_state_saved_before_a_parameter_existed_loads_at_its_default(
        tmp_path: Path, value: bool, loads: bool) -> None:
    """A saved model without a parameter added since (here tam.choice_transfer) ran as its
    default does: it loads into an agent at the default, and is refused by one that is not."""
    from tamwg_mj.model.params import TAMParams
    folder = _saved(tmp_path)
    meta = json.loads((folder / "model.json").read_text())
    del meta["params"]["tam"]["choice_transfer"]
    (folder / "model.json").write_text(json.dumps(meta))
    agent = TamWgAgent(ModelParams(tam=TAMParams(choice_transfer=value)), NAMES, BOUNDS, 0)
    if loads:
        agent.load(folder)
        assert agent.AffordancesSL.n_states > 0
    else:
        with pytest.raises(UserError, match="other model parameters"):
            agent.load(folder)


def test_a_state_without_a_parameter_that_changed_behaviour_is_refused(tmp_path: Path) -> None:
    """wg.in_place_m's default is not what the model did before it existed (a turn in place
    made a new node then): a state saved without it is refused even at the default."""
    folder = _saved(tmp_path)
    meta = json.loads((folder / "model.json").read_text())
    del meta["params"]["wg"]["in_place_m"]
    (folder / "model.json").write_text(json.dumps(meta))
    with pytest.raises(UserError, match="other model parameters"):
        TamWgAgent(ModelParams(), NAMES, BOUNDS, 0).load(folder)


@pytest.mark.parametrize("params, names", [(ModelParams(wg=WGParams(gamma=0.5)), NAMES),
                                           (ModelParams(), ("red", "green"))])
def test_other_parameters_or_landmarks_are_refused(tmp_path: Path, params: ModelParams,
                                                   names: tuple[str, ...]) -> None:
    folder = _saved(tmp_path)
    with pytest.raises(UserError, match="other model parameters or another maze"):
        TamWgAgent(params, names, BOUNDS, 0).load(folder)


def test_a_save_that_fails_midway_leaves_the_old_state_and_no_temporary_file(
        tmp_path: Path, monkeypatch) -> None:
    # The model is streamed into a temporary file (files.atomic_write_with), renamed at the end.
    agent = _trained()
    agent.save(tmp_path)
    before = (tmp_path / "model.npz").read_bytes()

    def broken(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez", broken)
    with pytest.raises(OSError):
        agent.save(tmp_path)
    assert (tmp_path / "model.npz").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.json", "model.npz"]
