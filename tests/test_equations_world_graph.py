"""WorldGraphL, MotivationalS and ActionSelectionS at the points where their documented rules
give a number [paper 2.2, 2.3, 3.15-3.17; docs/model.md, modules 15-17].
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tamwg_mj.model.motivation import (ActionSelectionS, MotivationalS, nearest_option,
                                       option_cells)
from tamwg_mj.model.params import ActionParams, TAMParams, WGParams
from tamwg_mj.model.world_graph import Arc, Node, WorldGraphL

ORIGIN = (0.0, 0.0)


def _wg(**kw: object) -> WorldGraphL:
    return WorldGraphL(WGParams(**kw), 4)


# --- Nodes: where they were active -----------------------------------------------------------
def test_node_is_near_within_the_radius_inclusive() -> None:
    node = Node(0)
    assert not node.near(np.zeros(2), 1e6)                 # never active: near nowhere
    node.remember(np.array([0.0, 0.0]))
    assert node.near(np.array([0.3, 0.4]), 0.5)            # distance 0.5 = radius
    assert not node.near(np.array([0.3, 0.41]), 0.5)


def test_node_remembers_places_more_than_five_cm_apart() -> None:
    node = Node(0)
    for x in (0.0, 0.05, 0.051, 0.06, 0.2):
        node.remember(np.array([x, 0.0]))
    assert node.places[:, 0].tolist() == [0.0, 0.051, 0.2]
    assert node.position == (0.0, 0.0)                     # no visit counted by remember


# --- Recognition, new nodes, arcs ----------------------------------------------------------------
def test_arc_records_the_direction_left_in_and_the_steps() -> None:
    wg = _wg()
    a, b = np.array([1.0, 0, 0, 0]), np.array([0, 1.0, 0, 0])
    assert wg.update(a, 2, True, ORIGIN) == 0
    wg.mark(2, a)
    wg.mark(2, a)                                          # two steps before the next node
    assert wg.update(b, 2, True, (0.0, 0.5)) == 1
    arc = wg.nodes[0].arcs[2]
    assert (arc.target, arc.steps) == (1, 2) and wg.n_arcs == 1 and wg.steps_since_node == 0
    assert wg.nodes[1].position == (0.0, 0.5)


def test_no_match_and_no_change_stays_at_the_current_node() -> None:
    wg = _wg()
    wg.update(np.array([1.0, 0, 0, 0]), 2, True, ORIGIN)
    assert wg.update(np.array([0, 0, 1.0, 0]), 4, False, ORIGIN) == 0
    assert set(wg.nodes[0].patterns) == {2, 4} and wg.n_nodes == 1


def test_recognition_threshold_and_radius() -> None:
    stored = np.array([1.0, 1.0, 1.0, 1.0, 1.0])
    wg = WorldGraphL(WGParams(similarity=0.8, merge_similarity=0.9, recognition_radius=0.5), 5)
    wg.update(stored, 0, True, ORIGIN)
    x = np.array([1.0, 1.0, 1.0, 1.0, 0.0])               # similarity 4/5 = 0.8: recognised
    assert wg.update(x, 0, True, (0.5, 0.0)) == 0          # 0.5 m away: still within radius
    assert wg.last_similarities == [(pytest.approx(0.8), 0)]
    assert wg.update(x, 0, True, (1.2, 0.0)) == 1          # 0.7 m from every place of node 0


def test_the_most_similar_node_wins_below_the_merge_threshold() -> None:
    wg = WorldGraphL(WGParams(similarity=0.6, merge_similarity=0.95), 3)
    wg.update(np.array([1.0, 1.0, 0.0]), 0, True, ORIGIN)
    wg.update(np.array([0.0, 1.0, 1.0]), 0, True, ORIGIN)
    assert wg.n_nodes == 2
    assert wg.n_nodes == 2                                 # 0.5 < 0.6: a new node
    assert wg.update(np.array([0.2, 1.0, 1.0]), 0, True, ORIGIN) == 1   # 1.0 beats 0.6


def test_two_strongly_active_nodes_merge_into_the_oldest() -> None:
    wg = WorldGraphL(WGParams(similarity=0.8, merge_similarity=0.85), 3)
    x = np.array([1.0, 1.0, 1.0])
    wg.update(x, 0, True, ORIGIN)                           # node 0
    wg.mark(2, x)
    wg.update(np.array([0.0, 0.0, 1.0]), 2, True, (0.0, 0.5))   # node 1, arc 0 -> 1
    wg.update(np.array([1.0, 0.0, 0.0]), 4, True, (0.0, 0.5))   # node 2
    wg.nodes[2].patterns[0] = x.copy()                     # both 0 and 2 now match x, facing 0
    wg.nodes[2].arcs[2] = Arc(1, 1, 0.7)
    wg.nodes[0].arcs[2].expectation = 0.2
    wg.nodes[2].weights[5], wg.nodes[0].weights[5] = 0.4, -0.1
    wg.nodes[2].remember(np.array([0.0, 0.3]))
    assert wg.update(x, 0, True, ORIGIN) == 0 and wg.merges == 1 and 2 not in wg.nodes
    kept = wg.nodes[0]
    assert kept.arcs[2].expectation == 0.7 and kept.arcs[2].target == 1   # the larger
    assert kept.weights[5] == 0.4                          # the larger weight
    assert set(kept.patterns) == {0, 4} and kept.near(np.array([0.0, 0.3]), 0.01)


# --- Learning -------------------------------------------------------------------------------
def test_general_and_node_learning_by_hand() -> None:
    wg = _wg(critic_rate=0.1, actor_rate=0.05, node_rate=0.04, gamma=0.85, trace_decay=0.6,
             normalised=False)
    a, b = np.array([2.0, 2.0, 0, 0]), np.array([0, 0, 1.0, 0])
    wg.update(a, 2, True, ORIGIN)
    assert wg.reinforce(1.0, a) == 0.0                     # nothing marked yet: no TD
    wg.mark(3, a)
    wg.update(b, 3, True, (0.5, 0.0))
    wg.critic[:] = [0.2, 0.0, 0.4, 0.0]
    delta = wg.reinforce(0.5, b)
    assert delta == pytest.approx(0.5 + 0.85 * 0.4 - 0.1)        # V(prev) = 0.2 * 0.5
    assert wg.critic == pytest.approx([0.2 + 0.1 * delta * 0.5, 0.1 * delta * 0.5, 0.4, 0.0])
    assert wg.actor[3] == pytest.approx([0.05 * delta * 0.5] * 2 + [0.0, 0.0])
    assert wg.nodes[0].weights[3] == pytest.approx(0.04 * delta)
    assert wg.nodes[0].traces[3] == pytest.approx(0.6)
    v_prev = float(wg.critic @ (a / 4))
    w1 = float(wg.nodes[0].weights[3])
    d2 = wg.reinforce(-0.05, b)
    assert d2 == pytest.approx(-0.05 - v_prev)                      # failure: no V(s')
    assert wg.nodes[0].weights[3] == pytest.approx(w1 + 0.04 * d2 * 0.6)   # weights add up


def test_normalised_steps_divide_by_x_dot_x() -> None:
    wg = _wg(critic_rate=0.1, actor_rate=0.05, normalised=True)
    a = np.array([1.0, 1.0, 0, 0])                          # x = (0.5, 0.5): x.x = 0.5
    wg.update(a, 0, True, ORIGIN)
    wg.mark(1, a)
    delta = wg.reinforce(1.0, a)
    assert wg.critic @ (a / 2) == pytest.approx(0.1 * delta)
    assert wg.actor[1] @ (a / 2) == pytest.approx(0.05 * delta)


def test_node_weights_are_clipped() -> None:
    wg = _wg(node_rate=1.0, weight_limit=0.3)
    a = np.array([1.0, 0, 0, 0])
    wg.update(a, 0, True, ORIGIN)
    wg.mark(0, a)
    wg.reinforce(5.0, a)
    assert wg.nodes[0].weights[0] == 0.3


def test_expectation_looks_ahead_discounted_and_divided_by_steps() -> None:
    wg = _wg(path_discount=0.8, path_depth=2)
    a, b, c = np.eye(4)[0], np.eye(4)[1], np.eye(4)[2]
    for k, (pat, d) in enumerate(((a, 0), (b, 0), (c, 0))):
        wg.update(pat, d, True, (float(k), 0.0))
        wg.mark(0, pat)
    wg.nodes[0].weights[0] = 0.1
    wg.nodes[1].weights[:] = [0.2, 0, 0, 0, -0.5, 0, 0, 0]
    wg.nodes[2].weights[5] = 0.9                          # two nodes ahead: beyond depth 2 - 1
    wg.nodes[0].arcs[0].steps = 2
    wg.current = 0
    ex = wg.expectations(np.zeros(4))
    inner = max(0.2, (0.2 + 0.8 * 0.9) / 1)                # node 1's best, one arc deeper
    assert ex[0] == pytest.approx((0.1 + 0.8 * inner) / 2)
    wg.nodes[1].weights[:] = -1.0
    wg.nodes[1].arcs.clear()
    assert wg.expectations(np.zeros(4))[0] == pytest.approx(0.1 / 2)   # max(ahead, 0)


def test_reset_trial_clears_traces_and_the_current_node() -> None:
    wg = _wg()
    a = np.eye(4)[0]
    wg.update(a, 0, True, ORIGIN)
    wg.mark(1, a)
    wg.reset_trial()
    assert wg.current is None and wg.steps_since_node == 0 and not wg.nodes[0].traces.any()
    assert list(wg.expectations(a)) == [0.0] * 8


# --- MotivationalS and ActionSelectionS ------------------------------------------------------
def _mot(lesion: str = "none", noise: float = 0.0) -> MotivationalS:
    return MotivationalS(ActionParams(noise_tam=noise, noise_wg=noise, stimulus_gain=0.6,
                                      stimulus_sigma=4.0), TAMParams(), WGParams(), 2.0,
                         np.random.default_rng(0), lesion)


def test_food_behind_is_coded_at_both_ends() -> None:
    f = _mot()([0], 2, np.zeros(8), np.zeros(8), 175.0, 0.5)
    assert f.st[5] == pytest.approx(0.3) and f.st[77] == pytest.approx(0.3)   # 5 = 4 + 1
    f = _mot()([0], 2, np.zeros(8), np.zeros(8), -171.0, 1.0)     # cells 74.2 and 2.2
    assert f.st[74] == f.st[2] == pytest.approx(0.6 * math.exp(-0.04 / 32))
    f = _mot()([0], 2, np.zeros(8), np.zeros(8), 169.0, 1.0)   # 11 degrees off: one end only
    assert f.st[76] == 0.0 and f.st.max() == pytest.approx(0.6 * math.exp(-0.04 / 32))


def test_expectation_bumps_sit_on_the_turn_to_each_direction() -> None:
    tam, wg = np.arange(8) / 10, np.arange(8)[::-1] / 10
    f = _mot()([90, -45, 180], 6, tam, wg, None, 1.0)          # facing south (6)
    assert f.re_tam[22] == pytest.approx(0.0) and f.re_tam[49] == pytest.approx(0.5)
    assert f.re_wg[49] == pytest.approx(0.2) and f.re_wg[22] == pytest.approx(0.7)
    assert not f.af[4] and not f.allowed[4]                    # the way back not an option


@pytest.mark.parametrize("lesion", ["tam", "wg"])
def test_a_lesion_cuts_one_term_and_its_noise(lesion: str) -> None:
    tam, wg = np.full(8, 0.5), np.full(8, 0.25)
    f = _mot(lesion, noise=1.0)([0], 2, tam, wg, None, 1.0)
    cut, kept = ((f.re_tam, f.noise_tam), (f.re_wg, f.noise_wg))[::1 if lesion == "tam" else -1]
    assert not cut[0].any() and not cut[1].any() and kept[0].any() and kept[1].any()
    assert f.total == pytest.approx(f.af + f.st + kept[0] + kept[1])


def test_allowed_cells_are_five_around_each_option() -> None:
    f = _mot()([0, 180], 2, np.zeros(8), np.zeros(8), None, 1.0)
    assert np.flatnonzero(f.allowed).tolist() == [38, 39, 40, 41, 42]
    f = _mot()([180], 2, np.zeros(8), np.zeros(8), None, 1.0)     # the only way: both ends
    assert np.flatnonzero(f.allowed).tolist() == [2, 3, 4, 5, 6, 74, 75, 76, 77, 78]
    assert option_cells(180) == [4, 76] and option_cells(-45) == [49]
    assert nearest_option(75, [180, -90]) == 180 and nearest_option(60, [180, -90]) == -90


def test_the_look_ahead_settles_the_step() -> None:
    from perception.ahead import Stretch
    sel = ActionSelectionS(ActionParams(step_length=0.5))
    f = _mot()([0], 2, np.zeros(8), np.zeros(8), None, 1.0)
    cross = (Stretch(0, 0.1, 17, True), Stretch(0.1, 0.3, 85, True), Stretch(0.3, 2, 17, True))
    assert sel(f, [0], {0: 2.0}, 2, {0: cross}).displacement_m == pytest.approx(0.2)
    assert sel(f, [0], {0: 2.0}, 2, {90: cross}).displacement_m == 0.5   # another turn's


@pytest.mark.parametrize("clearance, expected", [(2.0, 0.5), (0.6, 0.35), (0.5, 0.25),
                                                 (0.49, 0.0)])
def test_displacement_is_min_step_room_and_at_least_min_step(clearance: float,
                                                             expected: float) -> None:
    sel = ActionSelectionS(ActionParams(step_length=0.5, stop_distance=0.25, min_step=0.25))
    f = _mot()([0], 2, np.zeros(8), np.zeros(8), None, 1.0)
    a = sel(f, [0], {0: clearance}, 2)
    assert (a.turn_deg, a.direction, a.winner_cell) == (0, 2, 40)
    assert a.displacement_m == pytest.approx(expected)
