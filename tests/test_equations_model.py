"""The model core's equations at points where a wrong formula gives another number
(docs/model.md, module map; written to kill the mutants listed in docs/mutation.md).

Drive [P 3.2], the schemas' cells [P 3.3, 3.6, 3.8, 3.10], the feature detector layers'
competition and normalised Hebbian rule [P 3.4], min-overlap similarity, InputPCL's gains and
TAM's actor-critic [P 3.5]: every expected value is computed here from the documented rule.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tamwg_mj.model.affordances_sl import AffordancesSL
from tamwg_mj.model.drive import Drive
from tamwg_mj.model.fdl import FeatureDetectorLayer, InputPCL, similarities, similarity
from tamwg_mj.model.params import DriveParams, FDLParams, SchemaParams, TAMParams
from tamwg_mj.model.schemas import (TAIL_CUT, TURN_CENTRES, AffordancesPS, DynamicRL,
                                    LandmarksPS, WallsPS, bump, cell_to_turn, turn_bumps,
                                    turn_to_cell)


# --- Drive ----------------------------------------------------------------------------------
def test_drive_with_a_maximum_other_than_one() -> None:
    # mhv 2: d = mhv - phv, rv = (phv / mhv) * r, level = phv / mhv (not phv alone).
    p = DriveParams(max_hunger=2.0, initial=1.5, alpha=0.1, reduction=0.2, incentive=0.3)
    drive = Drive(p)
    assert drive.level == pytest.approx(0.75)
    out = drive.step(ate=True, food_seen=True)           # eating: r, and no incentive
    assert out.previous == 1.5
    assert out.hunger == pytest.approx((1.5 + 0.1 * 0.5) - 0.2 * 1.5)
    assert out.reward == pytest.approx(0.75 * 0.2)
    out = Drive(p).step(ate=False, food_seen=True)       # seen, not eaten: i * d
    assert out.hunger == pytest.approx(1.5 + 0.1 * 0.5 + 0.3 * 0.5) and out.reward == 0.0


def test_drive_is_clipped_to_its_range() -> None:
    up = Drive(DriveParams(max_hunger=2.0, initial=1.0, alpha=1.0, incentive=1.0))
    assert up.step(ate=False, food_seen=True).hunger == 2.0        # 1 + 1 + 1 > mhv
    assert up.level == 1.0
    down = Drive(DriveParams(initial=0.0, alpha=0.0, reduction=1.0))
    assert down.step(ate=True, food_seen=False).hunger == 0.0


# --- Schemas --------------------------------------------------------------------------------
@pytest.mark.parametrize("turn, cell", [(180, 4), (135, 13), (45, 31), (0, 40), (-90, 58),
                                        (-180, 76), (22.5, 35.5)])
def test_turn_cells_and_back(turn: float, cell: float) -> None:
    assert turn_to_cell(turn) == cell
    assert cell_to_turn(cell) == turn
    if turn == int(turn) and int(turn) % 45 == 0:
        assert TURN_CENTRES[int(turn)] == cell


def test_gaussian_height_width_and_tail_cut() -> None:
    b = bump(40.0, 2.0, height=0.5)
    assert b[40] == 0.5
    assert b[42] == pytest.approx(0.5 * math.exp(-4 / 8))             # exp(-d^2 / 2 sigma^2)
    assert b[46] == pytest.approx(0.5 * math.exp(-36 / 8))            # 0.0111 > the cut: kept
    assert b[47] == 0.0 and b[33] == 0.0                              # 0.0022 < 0.01: cut
    unit = bump(40.0, 2.0)
    assert unit[46] >= TAIL_CUT and np.count_nonzero(unit) == 13


def test_turn_bumps_sum_with_their_heights() -> None:
    out = turn_bumps([0, 180], [0.5, 2.0], 2.0)
    assert out[40] == 0.5 and out[4] == 2.0 and out[76] == 2.0      # 180 at both ends
    assert out[22] == 0.0


def test_affordances_schema_one_bump_per_snapped_turn_clipped() -> None:
    aps = AffordancesPS(SchemaParams())
    s = aps((0.0, 10.0, -170.0))           # 0 and 10 snap to one turn; -170 is the way back
    assert s[40] == 1.0 and s[4] == 1.0 and s[76] == 1.0
    wide = AffordancesPS(SchemaParams(affordance_sigma=20.0))((0.0, 45.0))
    assert wide.max() == 1.0 and wide.min() >= 0.0                   # overlapping: clipped


def test_walls_schema_clips_before_complementing() -> None:
    assert list(WallsPS()(np.array([1.5, -0.5, 0.25]))) == [0.0, 1.0, 0.75]


@pytest.mark.parametrize("bearing, cell", [(180.0, 2), (0.0, 40), (-180.0, 78), (90.0, 21)])
def test_landmark_bearing_cells(bearing: float, cell: int) -> None:
    lps = LandmarksPS(SchemaParams(landmark_sigma=3.0), ("red",))
    out = lps.one(bearing, 1.0)
    assert out[cell] == pytest.approx(1.0)
    assert out[cell + 3] == pytest.approx(math.exp(-9 / 18))          # sigma 3


@pytest.mark.parametrize("distance, cell", [(0.0, 82), (2.0, 82 + 76 * 0.4), (5.0, 158),
                                            (9.0, 158), (-1.0, 82)])
def test_landmark_distance_cells(distance: float, cell: float) -> None:
    lps = LandmarksPS(SchemaParams(landmark_max_distance=5.0), ("red",))
    out = lps.one(0.0, distance)
    assert np.argmax(out[80:]) + 80 == round(cell)
    assert out[80:].max() == pytest.approx(math.exp(-((round(cell) - cell) ** 2) / 18))


def test_landmark_rows_follow_the_names() -> None:
    lps = LandmarksPS(SchemaParams(), ("red", "blue"))
    out = lps({"blue": (0.0, 0.0), "green": (0.0, 0.0)})
    assert not out[0].any() and out[1, 40] == pytest.approx(1.0)


def test_dynamic_rl_cells_are_the_position_in_the_box() -> None:
    # Box 4 m x 2 m over 50 - 2 x 5 margin cells: 0.1 m per cell.
    drl = DynamicRL(SchemaParams(drl_size=50, drl_sigma=2.0), (-1.0, 3.0, 1.0, 3.0))
    assert drl.scale == pytest.approx(0.1)
    drl.reset((0.0, 2.0))
    assert drl.anchor == pytest.approx([5 + 10.0, 5 + 10.0])           # (row from y, col from x)
    drl.move(0.3, -0.5)
    assert drl.anchor == pytest.approx([15 - 5.0, 15 + 3.0])
    grid = drl().reshape(50, 50)
    assert grid[10, 18] == pytest.approx(1.0)
    assert grid[10, 19] == pytest.approx(math.exp(-1 / 8))            # exp(-d^2 / 8)
    assert grid[11, 19] == pytest.approx(math.exp(-2 / 8))
    assert grid[10, 25] == 0.0                                        # exp(-49 / 8) < 0.01


# --- Similarity and InputPCL ---------------------------------------------------------------
def test_min_overlap_similarity_is_relative_to_the_stored_pattern() -> None:
    a, b = np.array([1.0, 0.0, 2.0]), np.array([0.5, 1.0, 1.0])
    assert similarity(a, b) == pytest.approx((0.5 + 0.0 + 1.0) / 2.5)
    assert similarity(b, a) == pytest.approx((0.5 + 0.0 + 1.0) / 3.0)
    assert similarity(a, np.zeros(3)) == 0.0
    stored = np.vstack([b, np.zeros(3), a])
    assert similarities(a, stored) == pytest.approx([0.6, 0.0, 1.0])
    assert similarities(a, np.zeros((0, 3))).shape == (0,)


def test_input_pcl_scales_each_part_by_its_gain() -> None:
    out = InputPCL((1.0, 0.1, 0.5))(np.ones(2), np.ones(3), np.ones(1))
    assert list(out) == pytest.approx([1.0, 1.0, 0.1, 0.1, 0.1, 0.5])


# --- Feature detector layer ---------------------------------------------------------------
def test_competition_and_normalised_hebbian_step_by_hand() -> None:
    p = FDLParams(units=12, neighbourhoods=2, winners=3, connectivity=1.0, learning_rate=0.5)
    layer = FeatureDetectorLayer("t", 4, p, np.random.default_rng(3))
    w0 = layer.normalized_weights().astype(float)
    assert w0.sum(axis=0) == pytest.approx(np.ones(12))
    x = np.array([0.0, 1.0, 0.5, 0.0])
    act = x @ w0
    y = layer(x)
    expected = np.zeros(12)
    for h in range(2):                       # the 3 strongest of each 6 output 1, 2/3, 1/3
        hood = np.argsort(-act[h * 6:(h + 1) * 6], kind="stable")[:3] + h * 6
        expected[hood] = [1.0, 2 / 3, 1 / 3]
    assert y == pytest.approx(expected)
    grown = w0 * (1.0 + 0.5 * x[:, None] * y[None, :])      # w_ij *= 1 + rate x_i y_j ...
    assert layer.normalized_weights() == pytest.approx(grown / grown.sum(axis=0), rel=1e-5)
    assert layer.normalized_weights().sum(axis=0) == pytest.approx(np.ones(12))


def test_no_learning_leaves_the_weights() -> None:
    p = FDLParams(units=12, neighbourhoods=2, winners=3)
    for layer, learn in ((FeatureDetectorLayer("a", 4, p, np.random.default_rng(0)), False),
                         (FeatureDetectorLayer("b", 4, FDLParams(units=12, neighbourhoods=2,
                          winners=3, learning_rate=0.0), np.random.default_rng(0)), True)):
        w = layer.w.copy()
        assert np.count_nonzero(layer(np.array([1.0, 0.0, 1.0, 0.0]), learn=learn)) == 6
        assert np.array_equal(layer.w, w)


def test_saved_weights_of_another_shape_are_refused() -> None:
    p = FDLParams(units=12, neighbourhoods=2, winners=3)
    layer = FeatureDetectorLayer("t", 4, p, np.random.default_rng(0))
    state = {k: v.copy() for k, v in layer.state().items()}
    layer.load_state(state)
    with pytest.raises(ValueError, match="weights have shape"):
        layer.load_state({"t.weights": np.zeros((5, 12)), "t.colsum": state["t.colsum"]})
    with pytest.raises(ValueError, match="weight sums have shape"):
        layer.load_state({"t.weights": state["t.weights"], "t.colsum": np.zeros(11)})


# --- TAM: AffordancesSL ---------------------------------------------------------------------
def _sl(**kw: float) -> AffordancesSL:
    return AffordancesSL(TAMParams(**kw), 5)


def test_recognition_threshold_is_inclusive_and_stores_the_latest_pattern() -> None:
    sl = _sl(similarity=0.8)
    assert sl.recognise(np.ones(5)) == (0, True)
    x = np.array([1.0, 1.0, 1.0, 1.0, 0.0])                   # 4/5 = 0.8 of the stored one
    assert sl.recognise(x) == (0, False)
    assert np.array_equal(sl.patterns[0], x)
    assert sl.recognise(np.array([1.0, 1.0, 1.0, 0.9, 0.0])) == (0, False)   # 3.9/4 >= 0.8
    assert sl.recognise(np.array([1.0, 1.0, 0.0, 0.0, 0.0]))[0] == 1       # 2/3.9 < 0.8
    assert sl.n_states == 2 and sl.value.shape == (2,) and sl.actors.shape == (2, 8)


def test_td_step_by_hand() -> None:
    sl = _sl(critic_rate=0.2, actor_rate=0.04, gamma=0.85, trace_decay=0.8)
    a, b = np.eye(5)[0], np.eye(5)[1]
    sl.recognise(a)
    sl.mark(3)
    sl.recognise(b)
    sl.value[:] = [0.1, 0.5]
    delta = sl.reinforce(0.3)
    assert delta == pytest.approx(0.3 + 0.85 * 0.5 - 0.1)       # R + gamma V(s') - V(s)
    assert sl.value == pytest.approx([0.1 + 0.2 * delta, 0.5])
    assert sl.actors[0, 3] == pytest.approx(0.04 * delta) and sl.actors.sum() == sl.actors[0, 3]
    assert sl.traces[0, 3] == pytest.approx(0.8)
    assert sl.weights() == pytest.approx(sl.actors[1]) and sl.last_delta == delta
    v0 = float(sl.value[0])
    assert sl.reinforce(-0.05) == pytest.approx(-0.05 - v0)      # failure: V(s') dropped


def test_actor_weights_are_clipped_to_the_limit() -> None:
    sl = _sl(actor_rate=1.0, weight_limit=0.5)
    sl.recognise(np.eye(5)[0])
    sl.mark(1)
    sl.recognise(np.eye(5)[1])
    sl.reinforce(2.0)
    assert sl.actors[0, 1] == 0.5
    sl.reinforce(-9.0)
    assert sl.actors[0, 1] == -0.5


def test_no_state_no_td_and_a_new_trial_forgets_the_link() -> None:
    sl = _sl()
    assert sl.reinforce(1.0) == 0.0 and list(sl.weights()) == [0.0] * 8
    sl.mark(2)                                                    # no state yet: nothing marked
    sl.recognise(np.eye(5)[0])
    sl.mark(2)
    sl.reset_trial()
    assert sl.current is None and not sl.traces.any()
    sl.recognise(np.eye(5)[1])
    assert sl.reinforce(1.0) == 0.0 and sl.last_delta == 0.0
    w = sl.weights()
    w[:] = 7.0
    assert not sl.actors.any()                                    # weights() is a copy
