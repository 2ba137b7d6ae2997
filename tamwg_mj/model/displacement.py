"""How far the rat moves: a step, ended at a decision place rather than past or short of it.

The paper's rat moves a fixed distance per decision; in NSL the maze was drawn to fit the
step. On a maze of any size a fixed step lands anywhere: past a junction (a plus maze's centre
is stepped over), or on the thin stretch just before one where the wall ahead is already near
and the side openings do not yet show (a false dead end). Along the chosen opening the rat
perceives the stretches of constant affordances ahead (``perception.ahead``); the step is
kept when it ends in a proper place (a corridor, amid the decision place), and otherwise moved
to the middle of the decision place ahead (docs/model.md, "Displacement").

Terms, all along the chosen direction, sets of open directions as bit masks:
- the *current* stretch is the one the rat stands in;
- a *decision place* is where a way off to the side opens (a direction at right angles to
  the move) that the current stretch does not offer: the run of stretches, each at least
  ``MIN_DECISION_M`` long and seen to its end, over which that side stays open (a junction
  ahead, a bend, a radial maze's platform). Diagonals that open briefly at a junction's edge
  do not make one;
- a stretch is *settled* (a corridor, a dead end: where a move may end) when it is at least
  ``MIN_PLACE_M`` long and open only along the move (ahead, back); the thin band at a
  junction's edge, the diagonals that open on a wide junction's approach and the mouth of an
  arm on a platform are not. A move that stays in its stretch does not end within
  ``EDGE_M`` of a transitional one (where sensing noise decides which side it is on).
"""

from __future__ import annotations

from collections.abc import Sequence

from perception.ahead import Stretch
from perception.compass import turn_index

MIN_DECISION_M = 0.05
MIN_PLACE_M = 0.2
EDGE_M = 0.1           # a move does not end this close before a transitional stretch


def _is_subset(mask: int, of: int) -> bool:
    return mask & ~of == 0


def decision_place(stretches: Sequence[Stretch], turn_deg: float) -> tuple[float, float] | None:
    """(start, end) of the first decision place along a move in direction ``turn_deg`` (of
    the snapped frame the masks are in), or None."""
    if not stretches:
        return None
    k = turn_index(turn_deg)
    sides = (1 << ((k + 2) % 8)) | (1 << ((k - 2) % 8))
    new = sides & ~stretches[0].open_mask
    if not new:
        return None
    run: list[Stretch] = []
    for s in stretches[1:]:
        if s.open_mask & new and s.bounded:
            run.append(s)
        elif run:
            break
    run = [s for s in run if s.length_m >= MIN_DECISION_M] if run else run
    if not run:
        return None
    return (run[0].start_m, run[-1].end_m)


def settle(step_m: float, stretches: Sequence[Stretch], turn_deg: float) -> float:
    """Where a move of ``step_m`` in direction ``turn_deg`` along the stretches should end."""
    if not stretches:
        return step_m
    k = turn_index(turn_deg)
    ahead_bit = 1 << (k % 8)
    along = ahead_bit | (1 << ((k + 4) % 8))

    def settled(s: Stretch) -> bool:
        """Long enough, and open only along the move: a corridor, or the dead end at the
        wall ahead, seen closed all round (a stretch with nothing open ahead that is not the
        last, or whose sides were not seen, is the thin band before a junction or a bend
        whose way on does not show yet), where a move may end."""
        dead_end_ok = bool(s.open_mask & ahead_bit) or (s is stretches[-1] and s.bounded
                                                         and s.known)
        return s.length_m >= MIN_PLACE_M and _is_subset(s.open_mask, along) and dead_end_ok

    place = decision_place(stretches, turn_deg)
    current = stretches[0]
    if step_m <= current.end_m:                    # still in the current stretch ...
        nxt = stretches[1] if len(stretches) > 1 else None
        edge = current.end_m - EDGE_M
        if nxt is not None and nxt.open_mask != current.open_mask and not settled(nxt) \
                and step_m > edge > 0 and (place is None or nxt.start_m < place[0] - 1e-9):
            return edge                            # ... but not at the edge of a transition
        return step_m
    landing = next((s for s in stretches if s.start_m <= step_m <= s.end_m), stretches[-1])
    if place is not None:
        start, end = place
        if abs(step_m - (start + end) / 2) <= max((end - start) / 4, MIN_PLACE_M / 2):
            return step_m                          # the step ends amid the decision place
        if landing.end_m <= start + 1e-9 and settled(landing):
            return step_m                          # a corridor before it
        return (start + end) / 2                   # past it, or on its approach
    if settled(landing) or (landing is stretches[-1] and landing.known):
        return step_m                              # a corridor, or short of the wall ahead
    nxt = next((s for s in stretches[1:] if settled(s) and s.start_m > step_m), None)
    if nxt is not None:
        return min(nxt.start_m + MIN_PLACE_M, nxt.middle_m)
    # Nothing settled ahead that the rat can see (a junction still hidden behind its
    # corners): stop short, in the corridor it is in, and look again from there.
    last = next((s for s in reversed(stretches) if s.end_m < step_m and settled(s)), None)
    if last is not None and last.end_m - MIN_PLACE_M / 2 > 0:
        return max(last.start_m, last.end_m - MIN_PLACE_M / 2)
    return step_m
