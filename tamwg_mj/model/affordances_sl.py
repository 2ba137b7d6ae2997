"""AffordancesSL: the affordances state layer of TAM [paper 3.5].

Nodes are created on demand: the AffordancesFDL pattern is searched for among the stored ones;
if none is similar a new node stores it, otherwise the recognised node is activated and stores
the most recent pattern. Each node has an adaptive critic (a value) and eight actors, one per
absolute direction, with eligibility traces.

Reinforcement (docs/model.md, "TAM learning"): positive, proportional to hunger, when the last
movement let the rat perceive food; a small negative value when it did not, which is treated as
terminal (the critic's prediction of the next state is dropped) [reference 1, ``reinforce``].
The TD error delta = R + gamma * V(s') - V(s) trains the critic of the state the move left and
every actor through its eligibility trace, w += alpha * delta * e, then e *= lambda.

A richer choice point (``TAMParams.choice_transfer``, off by default; docs/model.md, "A richer
choice point"): a novel pattern whose ways forward include every way of a known choice point
(two ways or more) and more is taken as that choice point, so what TAM learnt at a T's junction
is what it does on a radial maze's centre, as Guazzelli's account of O'Keefe's probes needs.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from perception.compass import snap_turn
from tamwg_mj.model.fdl import similarities
from tamwg_mj.model.params import N_DIRECTIONS, TAMParams


class AffordancesSL:
    """Affordance states with one actor-critic each."""

    def __init__(self, params: TAMParams, pattern_size: int) -> None:
        self.p = params
        self.pattern_size = pattern_size
        self.patterns = np.zeros((0, pattern_size))
        self.value = np.zeros(0)
        self.actors = np.zeros((0, N_DIRECTIONS))
        self.traces = np.zeros((0, N_DIRECTIONS))
        # Each state's ways forward when it was made: egocentric turns in slots of 45 degrees
        # (slot = turn / 45 mod 8), the way back left out.
        self.ways = np.zeros((0, N_DIRECTIONS), dtype=bool)
        self.current: int | None = None
        self.previous: int | None = None
        self.last_delta = 0.0
        # patterns.sum(axis=1), kept as patterns change (a cache, not state): it is rebuilt
        # whenever ``patterns`` is another array than the one it was summed from.
        self._totals = np.zeros(0)
        self._totals_of: np.ndarray | None = None

    @property
    def n_states(self) -> int:
        return self.patterns.shape[0]

    def reset_trial(self) -> None:
        """A new trial: no TD link to the last trial's final state; traces cleared."""
        self.current = None
        self.previous = None
        self.traces[:] = 0.0

    def recognise(self, afdl: np.ndarray, turns: Iterable[float] = ()) -> tuple[int, bool]:
        """Activate (or create) the state of pattern ``afdl``, perceived with the open
        ``turns`` (degrees, egocentric); returns (state, changed)."""
        if self._totals_of is not self.patterns:
            self._totals, self._totals_of = self.patterns.sum(axis=1), self.patterns
        sims = similarities(afdl, self.patterns, self._totals)
        ways = forward_ways(turns)
        if sims.size and sims.max() >= self.p.similarity:
            state = int(np.argmax(sims))
            self.patterns[state] = afdl
            self._totals[state] = self.patterns[state].sum()    # (a row's sum is its axis-1 sum)
        elif self.p.choice_transfer and (known := self.choice_point_within(ways)) is not None:
            state = known       # the known choice point keeps its own pattern
        else:
            state = self.n_states
            self.ways = np.vstack([self.ways, ways[None, :]])
            self.patterns = np.vstack([self.patterns, afdl[None, :]])
            self._totals = np.append(self._totals, self.patterns[state].sum())
            self._totals_of = self.patterns
            self.value = np.append(self.value, 0.0)
            self.actors = np.vstack([self.actors, np.zeros((1, N_DIRECTIONS))])
            self.traces = np.vstack([self.traces, np.zeros((1, N_DIRECTIONS))])
        self.previous, self.current = self.current, state
        changed = self.previous is None or self.previous != state
        return state, changed

    def choice_point_within(self, ways: np.ndarray) -> int | None:
        """The known choice point (two ways forward or more) whose ways are all among
        ``ways``, which has more: the oldest that fits, the one learnt longest (a state made
        later in a new maze, from a partial view of it, does not take its place); None when
        ``ways`` has fewer than three or no state fits."""
        if ways.sum() < 3 or self.n_states == 0:
            return None
        counts = self.ways.sum(axis=1)
        fits = (counts >= 2) & (counts < ways.sum()) & ~np.any(self.ways & ~ways, axis=1)
        return int(np.argmax(fits)) if fits.any() else None

    def reinforce(self, reinforcement: float) -> float:
        """TD update for the move that led from the previous state to the current one."""
        prev, cur = self.previous, self.current
        if prev is None or cur is None:
            self.last_delta = 0.0
            return 0.0
        p = self.p
        future = 0.0 if reinforcement < 0 else p.gamma * self.value[cur]
        delta = reinforcement + future - self.value[prev]
        self.value[prev] += p.critic_rate * delta
        self.actors += p.actor_rate * delta * self.traces
        np.clip(self.actors, -p.weight_limit, p.weight_limit, out=self.actors)
        self.traces *= p.trace_decay
        self.last_delta = float(delta)
        return float(delta)

    def mark(self, direction: int) -> None:
        """The rat is about to move in ``direction`` from the current state: full eligibility."""
        if self.current is not None:
            self.traces[self.current, direction] = 1.0

    def weights(self) -> np.ndarray:
        """The eight actor weights of the current state (zeros before any state)."""
        if self.current is None:
            return np.zeros(N_DIRECTIONS)
        return self.actors[self.current].copy()

    def state(self) -> dict[str, np.ndarray]:
        return {"asl.patterns": self.patterns, "asl.value": self.value,
                "asl.actors": self.actors, "asl.traces": self.traces, "asl.ways": self.ways}

    def load_state(self, arrays: dict[str, np.ndarray]) -> None:
        self.patterns = np.array(arrays["asl.patterns"], dtype=float)
        self.value = np.array(arrays["asl.value"], dtype=float)
        self.actors = np.array(arrays["asl.actors"], dtype=float)
        self.traces = np.array(arrays["asl.traces"], dtype=float)
        # A state saved without its ways (formats 2 and 3, and early format 4): none known, so
        # no saved state is a choice point to match.
        self.ways = np.array(arrays["asl.ways"], dtype=bool) if "asl.ways" in arrays else \
            np.zeros((len(self.value), N_DIRECTIONS), dtype=bool)
        # Every row is a state: a file whose arrays disagree would fail mid-run, not here.
        n = len(self.value)
        shapes = {"asl.value": (self.value.shape, (n,)),
                  "asl.patterns": (self.patterns.shape, (n, self.pattern_size)),
                  "asl.actors": (self.actors.shape, (n, N_DIRECTIONS)),
                  "asl.traces": (self.traces.shape, (n, N_DIRECTIONS)),
                  "asl.ways": (self.ways.shape, (n, N_DIRECTIONS))}
        for key, (got, want) in shapes.items():
            if got != want:
                raise ValueError(f"{key} has shape {got}, {want} expected")


def forward_ways(turns: Iterable[float]) -> np.ndarray:
    """The ways forward among ``turns`` (egocentric degrees) as 8 slots of 45 degrees."""
    ways = np.zeros(N_DIRECTIONS, dtype=bool)
    for t in turns:
        snapped = snap_turn(t)
        if snapped != 180:
            ways[(snapped // 45) % N_DIRECTIONS] = True
    return ways
