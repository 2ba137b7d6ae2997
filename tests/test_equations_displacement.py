"""Where a move ends (tamwg_mj/model/displacement.py; docs/model.md, module 17): the rules of
the module's docstring on hand-made stretches, for a move straight ahead (turn 0).

Masks are in the move's frame: bit 0 ahead, 4 back, 2 and 6 the sides, 1 and 7 diagonals.
"""

from __future__ import annotations

import pytest

from perception.ahead import Stretch
from tamwg_mj.model.displacement import MIN_PLACE_M, decision_place, settle

AHEAD, BACK, LEFT, RIGHT, DIAG = 1 << 0, 1 << 4, 1 << 2, 1 << 6, 1 << 1
CORRIDOR = AHEAD | BACK
T_JUNCTION = LEFT | RIGHT | BACK              # the arms of a T, its far wall ahead
CROSS = CORRIDOR | LEFT | RIGHT               # a plus maze's centre
BAND = CORRIDOR | DIAG                        # a diagonal opening briefly: transitional


def S(start: float, end: float, mask: int, bounded: bool = True, known: bool = True) -> Stretch:
    return Stretch(start, end, mask, bounded, known)


# --- Decision places ---------------------------------------------------------------------------
def test_a_decision_place_is_the_run_where_a_new_side_opens() -> None:
    assert decision_place((), 0) is None
    assert decision_place((S(0, 2, CORRIDOR),), 0) is None
    assert decision_place((S(0, 0.6, CORRIDOR), S(0.6, 1.1, T_JUNCTION)), 0) == (0.6, 1.1)
    run = (S(0, 0.4, CORRIDOR), S(0.4, 0.5, CROSS), S(0.5, 0.9, T_JUNCTION), S(0.9, 2, CORRIDOR))
    assert decision_place(run, 0) == (0.4, 0.9)             # both stretches keep a side open
    # A side already open where the rat stands is no new place; a diagonal never makes one.
    assert decision_place((S(0, 0.5, CORRIDOR | LEFT), S(0.5, 1, T_JUNCTION)), 0) == (0.5, 1.0)
    assert decision_place((S(0, 0.5, CORRIDOR), S(0.5, 1, BAND)), 0) is None


def test_a_decision_place_needs_its_end_seen_and_some_length() -> None:
    assert decision_place((S(0, 0.6, CORRIDOR), S(0.6, 1.1, T_JUNCTION, bounded=False)), 0) is None
    assert decision_place((S(0, 0.6, CORRIDOR), S(0.6, 0.64, T_JUNCTION)), 0) is None  # < 5 cm
    assert decision_place((S(0, 0.6, CORRIDOR), S(0.6, 0.65, T_JUNCTION)), 0) == (0.6, 0.65)
    # A side view of the move: turn +90, whose sides are the move's ahead and back bits.
    assert decision_place((S(0, 0.6, LEFT | RIGHT), S(0.6, 1.0, LEFT | RIGHT | AHEAD)), 90) \
        == (0.6, 1.0)


# --- Where the move ends ------------------------------------------------------------------------
def test_no_stretches_or_a_plain_corridor_keeps_the_step() -> None:
    assert settle(0.5, (), 0) == 0.5
    assert settle(0.5, (S(0, 2, CORRIDOR),), 0) == 0.5


def test_a_step_amid_the_decision_place_is_kept() -> None:
    st = (S(0, 0.3, CORRIDOR), S(0.3, 0.8, T_JUNCTION))
    assert settle(0.5, st, 0) == 0.5                       # |0.5 - 0.55| <= (0.8 - 0.3) / 4


def test_a_step_past_the_decision_place_ends_in_its_middle() -> None:
    st = (S(0, 0.1, CORRIDOR), S(0.1, 0.3, CROSS), S(0.3, 2, CORRIDOR))
    assert settle(0.5, st, 0) == pytest.approx(0.2)        # the plus maze's centre, not past it
    t = (S(0, 0.3, CORRIDOR), S(0.3, 0.8, T_JUNCTION))
    assert settle(0.8, t, 0) == pytest.approx(0.55)        # 0.25 from its middle: > 0.5 / 4


def test_a_step_short_of_the_decision_place_is_kept() -> None:
    st = (S(0, 0.6, CORRIDOR), S(0.6, 1.1, T_JUNCTION))
    assert settle(0.55, st, 0) == 0.55                     # the edge rule is for transitions


def test_a_step_to_the_very_end_of_its_stretch_keeps_off_the_transition() -> None:
    st = (S(0, 0.5, CORRIDOR), S(0.5, 0.55, BAND), S(0.55, 2, CORRIDOR))
    assert settle(0.5, st, 0) == pytest.approx(0.4)


def test_a_step_into_a_corridor_before_the_decision_place_is_kept() -> None:
    st = (S(0, 0.2, BAND), S(0.2, 1.0, CORRIDOR), S(1.0, 1.5, T_JUNCTION))
    assert settle(0.5, st, 0) == 0.5
    short = (S(0, 0.2, BAND), S(0.2, 0.35, CORRIDOR), S(0.35, 1.5, T_JUNCTION))
    assert settle(0.3, short, 0) == pytest.approx((0.35 + 1.5) / 2)   # 0.15 m: no corridor


def test_a_step_stops_short_of_the_edge_of_a_transition() -> None:
    st = (S(0, 0.6, CORRIDOR), S(0.6, 0.7, BAND), S(0.7, 1.2, T_JUNCTION))
    assert settle(0.55, st, 0) == pytest.approx(0.5)       # 0.1 m before the band
    assert settle(0.5, st, 0) == 0.5                       # at the edge itself: kept
    settled_next = (S(0, 0.6, CORRIDOR), S(0.6, 2.0, BACK))     # a dead end: a place
    assert settle(0.55, settled_next, 0) == 0.55


def test_a_step_on_a_transition_moves_on_to_the_corridor_after_it() -> None:
    st = (S(0, 0.3, CORRIDOR), S(0.3, 0.6, BAND), S(0.6, 2.0, CORRIDOR))
    assert settle(0.5, st, 0) == pytest.approx(0.6 + MIN_PLACE_M)
    near = (S(0, 0.3, CORRIDOR), S(0.3, 0.6, BAND), S(0.6, 0.9, CORRIDOR))
    assert settle(0.5, near, 0) == pytest.approx(0.75)     # its middle, when nearer


def test_nothing_settled_in_view_stops_in_the_corridor_the_rat_is_in() -> None:
    st = (S(0, 0.3, CORRIDOR), S(0.3, 0.9, BAND, bounded=False, known=False))
    assert settle(0.5, st, 0) == pytest.approx(0.3 - MIN_PLACE_M / 2)
    nothing = (S(0, 0.05, BAND), S(0.05, 0.9, BAND, bounded=False, known=False))
    assert settle(0.5, nothing, 0) == 0.5


def test_a_dead_end_seen_closed_all_round_is_a_place_to_stop() -> None:
    st = (S(0, 0.3, CORRIDOR), S(0.3, 0.6, BACK))
    assert settle(0.5, st, 0) == 0.5
    unseen = (S(0, 0.3, CORRIDOR), S(0.3, 0.6, BACK, known=False))
    assert settle(0.5, unseen, 0) == pytest.approx(0.3 - MIN_PLACE_M / 2)
