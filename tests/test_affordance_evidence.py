"""AffordanceEvidence: openings believed over looks (our addition, docs/model.md)."""

from __future__ import annotations

import dataclasses

import pytest

from perception.ahead import Stretch
from tamwg_mj.model.affordance_evidence import AffordanceEvidence, absolute_mask, relative_turns
from tamwg_mj.model.params import SchemaParams
from tamwg_mj.model.rat import RatState

NORTH = 2          # heading index: 90 degrees
CORRIDOR = 1 << 0 | 1 << 4          # ahead and behind open (frame of the heading)


def look(turns: tuple[int, ...], y: float = 0.0, heading: int = NORTH,
         ahead: dict | None = None) -> RatState:
    return RatState(0.0, y, 45.0 * heading, heading, (0.0, 0.0), turns,
                    {t: 1.0 for t in turns}, {}, None, None, ahead or {})


def moved_along_corridor(ev: AffordanceEvidence) -> None:
    """The rat at y = 0 looked ahead along the corridor (open both ways for 2 m) and moves
    0.5 m north: it expects the corridor on arrival."""
    here = look((0, 180), ahead={0: (Stretch(0.0, 2.0, CORRIDOR, True),)})
    assert ev(here) == ((0, 180), True)
    ev.expect(here, 0, NORTH, 0.5)


def test_masks_round_trip():
    for heading in range(8):
        for turns in [(0,), (-90, 90, 180), (-135, -45, 45, 135), ()]:
            assert relative_turns(absolute_mask(turns, heading), heading) == tuple(sorted(turns))


def test_first_look_is_the_percept():
    ev = AffordanceEvidence(SchemaParams())
    assert ev(look((-90, 0, 90))) == ((-90, 0, 90), True)


def test_an_expected_opening_missed_once_is_believed_and_looked_at_again():
    ev = AffordanceEvidence(SchemaParams())
    moved_along_corridor(ev)
    assert ev(look((180,), y=0.5)) == ((0, 180), False)       # a dropout hid the way ahead
    assert ev(look((0, 180), y=0.5)) == ((0, 180), True)      # seen again: act on it


def test_an_opening_missed_look_after_look_closes():
    p = SchemaParams(affordance_decay=0.75, affordance_threshold=0.5, affordance_max_looks=9)
    ev = AffordanceEvidence(p)
    moved_along_corridor(ev)
    # 0.75, then 0.5625: believed; 0.42 after the third miss: closed, the look is conclusive.
    assert ev(look((180,), y=0.5)) == ((0, 180), False)
    assert ev(look((180,), y=0.5)) == ((0, 180), False)
    assert ev(look((180,), y=0.5)) == ((180,), True)


def test_looks_at_one_place_are_capped():
    ev = AffordanceEvidence(dataclasses.replace(SchemaParams(), affordance_max_looks=2))
    moved_along_corridor(ev)
    assert ev(look((180,), y=0.5))[1] is False
    assert ev(look((180,), y=0.5)) == ((0, 180), True)        # the cap: act on the belief


def test_a_look_that_sees_nothing_tells_nothing():
    ev = AffordanceEvidence(SchemaParams())
    moved_along_corridor(ev)
    assert ev(look((), y=0.5)) == ((0, 180), False)
    assert ev(look((), y=0.5)) == ((0, 180), False)           # no decay on an empty look
    assert ev(look((0, 180), y=0.5)) == ((0, 180), True)


def test_an_opening_never_expected_is_believed_at_once():
    ev = AffordanceEvidence(SchemaParams())
    moved_along_corridor(ev)
    assert ev(look((-90, 0, 90, 180), y=0.5)) == ((-90, 0, 90, 180), True)


def test_the_look_ahead_is_read_where_the_rat_arrived():
    """Arrival 1.5 m along: the stretch there (a junction, open left and right too)."""
    ev = AffordanceEvidence(SchemaParams())
    junction = CORRIDOR | 1 << 2 | 1 << 6
    here = look((0, 180), ahead={0: (Stretch(0.0, 1.2, CORRIDOR, True),
                                     Stretch(1.2, 1.8, junction, True))})
    ev(here)
    ev.expect(here, 0, NORTH, 1.5)
    assert ev(look((0, 90, 180), y=1.5)) == ((-90, 0, 90, 180), False)   # -90 expected
    assert ev(look((-90, 0, 90, 180), y=1.5)) == ((-90, 0, 90, 180), True)


@pytest.mark.parametrize("seen", [(180,), (0, 180), ()])
def test_decay_zero_is_the_papers_percept_alone(seen):
    ev = AffordanceEvidence(dataclasses.replace(SchemaParams(), affordance_decay=0.0))
    moved_along_corridor(ev)
    assert ev(look(seen, y=0.5)) == (seen, True)


def test_a_new_trial_forgets():
    ev = AffordanceEvidence(SchemaParams())
    moved_along_corridor(ev)
    ev.reset_trial()
    assert ev(look((180,), y=0.5)) == ((180,), True)


def test_the_way_it_came_is_expected_after_a_move():
    ev = AffordanceEvidence(SchemaParams())
    here = look((0, 180))                       # no look ahead at all
    ev(here)
    ev.expect(here, 0, NORTH, 0.5)
    assert ev(look((0,), y=0.5)) == ((0, 180), False)         # the way back hidden: look again


def test_an_unexpected_dead_end_is_looked_at_twice_an_expected_one_once():
    ev = AffordanceEvidence(SchemaParams())
    here = look((0, 180))
    ev(here)
    ev.expect(here, 0, NORTH, 0.5)              # nothing seen ahead: no dead end expected
    assert ev(look((180,), y=0.5)) == ((180,), False)
    assert ev(look((180,), y=0.5)) == ((180,), True)
    end = 1 << 4                                # only the way back, seen from afar
    here = look((0, 180), ahead={0: (Stretch(0.0, 0.4, CORRIDOR, True),
                                     Stretch(0.4, 0.6, end, True))})
    ev.reset_trial()
    ev(here)
    ev.expect(here, 0, NORTH, 0.5)
    assert ev(look((180,), y=0.5)) == ((180,), True)
