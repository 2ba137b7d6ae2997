"""AffordanceEvidence: the openings the rat believes in, from its looks at a place [D].

Our addition, not in the paper (docs/model.md, "Affordance evidence"). The paper's
AffordancesPS codes the affordances perceived at each step. With faulty sensors an opening
flickers (a range dropout leaves its sector unknown, and unknown is not open; a noisy reading
blocks its band); every flicker is a new affordance pattern, hence a new affordance state and a
new world-graph place. Perception reports an opening only when it saw a robot-wide band free,
and a closure whenever it did not: an opening seen is strong evidence, one not seen is weak.

The rat looks at a place from the place before, along its move (the stretches ahead,
``perception.ahead``, judged as it will perceive the place on arrival), then on arrival, and
again whenever a look contradicts what it expected. Per absolute direction d the evidence is

    e_d = max(o_d, decay * prior_d)

with o_d = 1 when d is seen open in this look (else 0) and prior_d what the rat expected:
after a move, 1 where the look ahead along it saw d open at the place reached (by odometry),
else 0; after a look in place, the evidence so far; at a trial's start (or where the look
ahead did not reach) 0. A direction is believed open when e_d >= threshold.

A look is *conclusive* when every opening believed is seen. When it is not (an expected opening
is missing, or nothing at all is seen, which no place of a maze offers), the rat looks again,
facing as it does, up to ``max_looks`` looks at one place, and the model takes no step on it.
A look that sees nothing tells nothing: it leaves the evidence as it was. With the defaults
(decay 0.75, threshold 0.5) an opening expected but not seen is believed over two more looks
and closed when the third misses it too (0.75, 0.56, 0.42); an opening never expected is
believed as soon as it is seen. decay = 0 switches the module off (the paper's percept alone).
Without faults the look ahead sees what the rat perceives on arrival, or less (what hides
behind a corner), so every look is conclusive and the belief is the percept: nothing changes.

The state (evidence, looks, expectation) lives within a trial; checkpoints are taken between
trials, where ``reset_trial`` clears it, so a resumed run needs none of it saved.
"""

from __future__ import annotations

import math

import numpy as np

from perception.ahead import Stretch
from perception.compass import N_DIRECTIONS, relative_index
from tamwg_mj.model.params import SchemaParams
from tamwg_mj.model.rat import RatState

# What the last decision expects of the next look: a move (the stretches ahead along it, the
# heading they were judged from, the move's direction, the odometric start), a look in place,
# or nothing.
Expectation = tuple[tuple[Stretch, ...], int, int, tuple[float, float]] | str | None
IN_PLACE = "in place"


def absolute_mask(turns: tuple[int, ...], heading_index: int) -> np.ndarray:
    """0/1 per absolute direction (8) of the turns open from ``heading_index``."""
    out = np.zeros(N_DIRECTIONS)
    for t in turns:
        out[(heading_index + relative_index(t)) % N_DIRECTIONS] = 1.0
    return out


def relative_turns(open_dirs: np.ndarray, heading_index: int) -> tuple[int, ...]:
    """The turns (multiples of 45, 180 for the way back) to the open absolute directions."""
    turns = []
    for d in np.flatnonzero(open_dirs):
        k = (int(d) - heading_index) % N_DIRECTIONS
        turns.append(180 if k == 4 else 45 * (k if k < 4 else k - N_DIRECTIONS))
    return tuple(sorted(turns))


def landing_mask(stretches: tuple[Stretch, ...], heading_index: int, travelled_m: float
                 ) -> np.ndarray:
    """0/1 per absolute direction: what the look ahead saw open ``travelled_m`` along the move
    (its masks are in the frame of the heading it was judged from); 0s beyond its reach."""
    out = np.zeros(N_DIRECTIONS)
    s = max(travelled_m, 0.0)
    land = next((q for q in stretches if q.start_m - 1e-9 <= s <= q.end_m + 1e-9), None)
    if land is not None:
        for k in range(N_DIRECTIONS):
            if land.open_mask >> k & 1:
                out[(heading_index + k) % N_DIRECTIONS] = 1.0
    return out


class AffordanceEvidence:
    """Evidence per absolute direction that it is open, integrated over the rat's looks."""

    def __init__(self, params: SchemaParams) -> None:
        self.decay = params.affordance_decay
        self.threshold = params.affordance_threshold
        self.max_looks = params.affordance_max_looks
        self.evidence = np.zeros(N_DIRECTIONS)
        self.looks = 0                      # looks taken at the current place
        self._expect: Expectation = None

    def reset_trial(self) -> None:
        """A new trial: the rat knows nothing yet of where it is put."""
        self.evidence = np.zeros(N_DIRECTIONS)
        self.looks = 0
        self._expect = None

    def _prior(self, rat: RatState) -> tuple[np.ndarray, np.ndarray]:
        """(what the rat expects of this look, what the look ahead alone saw there)."""
        exp = self._expect
        if exp == IN_PLACE:
            return self.evidence, self.evidence
        if exp is None or isinstance(exp, str):
            return np.zeros(N_DIRECTIONS), np.zeros(N_DIRECTIONS)
        stretches, heading, direction, (x0, y0) = exp
        a = math.radians(45.0 * direction)
        travelled = (rat.x - x0) * math.cos(a) + (rat.y - y0) * math.sin(a)
        ahead = landing_mask(stretches, heading, travelled)
        prior = ahead.copy()
        if travelled > 0:
            prior[(direction + N_DIRECTIONS // 2) % N_DIRECTIONS] = 1.0   # the way it came
        return prior, ahead

    def __call__(self, rat: RatState) -> tuple[tuple[int, ...], bool]:
        """Take this look: (the turns believed open, whether the rat should act on it)."""
        seen = absolute_mask(rat.turns, rat.heading_index)
        if self.decay == 0.0:                     # switched off: the paper's percept alone
            self.evidence = seen
            return tuple(rat.turns), True
        prior, ahead = self._prior(rat)
        after_move = isinstance(self._expect, tuple)
        any_seen = bool(seen.any())
        if any_seen:
            self.evidence = np.maximum(seen, self.decay * prior)
        elif self._expect != IN_PLACE:
            self.evidence = prior                 # nothing seen: no evidence either way
        self._expect = IN_PLACE                   # a look again is taken from here
        self.looks += 1
        believed = self.evidence >= self.threshold
        conclusive = any_seen and not np.any(believed & (seen == 0))
        # A dead end (one way only) met after a move that did not expect it is looked at again:
        # a false one turns the rat back mid-corridor, and every place on the way back is new.
        if conclusive and after_move and seen.sum() == 1 and \
                not np.array_equal(ahead > 0, seen > 0):
            conclusive = False
        return relative_turns(believed, rat.heading_index), conclusive or \
            self.looks >= self.max_looks

    def expect(self, rat: RatState, turn: int, direction: int, displacement_m: float) -> None:
        """The rat turns by ``turn`` to ``direction`` and moves ``displacement_m``: what it saw
        ahead along that move is what it expects of its next look."""
        self.looks = 0
        if displacement_m <= 0:
            self._expect = IN_PLACE
            return
        stretches = tuple(rat.ahead.get(turn, ()))
        self._expect = (stretches, rat.heading_index, direction, (rat.x, rat.y))
