"""MotivationalS and ActionSelectionS [paper 2.3, 3.16, 3.17].

    I(i, t) = AF(i, t) + ST(i, t) + (RE_TAM(i, t) + noise_tam) + (RE_WG(i, t) + noise_wg)

over the 80 cells; a winner-take-all over I, restricted to the cells of available affordances,
gives the next heading (one of eight), the turn to it and the displacement.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from tamwg_mj.model.params import N_CELLS, N_DIRECTIONS, ActionParams, TAMParams, WGParams
from perception.compass import absolute_direction
from tamwg_mj.model.displacement import settle
from tamwg_mj.model.schemas import TURN_CENTRES, bump, turn_bumps, turn_to_cell, unit_field


@dataclass(frozen=True)
class MotivationFields:
    """The fields that sum to I (each 80 cells)."""

    af: np.ndarray
    st: np.ndarray
    re_tam: np.ndarray
    re_wg: np.ndarray
    noise_tam: np.ndarray
    noise_wg: np.ndarray
    total: np.ndarray
    allowed: np.ndarray     # bool mask of the cells the winner may take


def action_affordances(turns: list[int]) -> list[int]:
    """The turns the rat may take: the way back only when it is the sole option [reference 5]."""
    forwardish = [t for t in turns if t != 180]
    return forwardish if forwardish else list(turns)


class MotivationalS:
    """Builds the input I to action selection."""

    def __init__(self, action: ActionParams, tam: TAMParams, wg: WGParams, aff_sigma: float,
                 rng: np.random.Generator, lesion: str = "none",
                 probe_lesion: str = "none") -> None:
        self.a, self.tam, self.wg = action, tam, wg
        self.aff_sigma = aff_sigma
        self.rng = rng
        self.lesion, self.probe_lesion = lesion, probe_lesion
        self.on_probe = False           # set per trial (TamWgAgent.reset_trial)

    @property
    def cuts(self) -> frozenset[str]:
        """The learners cut from I now: the lesion's, and on a probe the probe lesion's."""
        return frozenset({self.lesion, self.probe_lesion if self.on_probe else "none"}) - \
            {"none"}

    def __call__(self, turns: list[int], heading_index: int, tam_weights: np.ndarray,
                 wg_expectations: np.ndarray, food_bearing: float | None,
                 hunger_level: float, water_bearing: float | None = None,
                 thirst_level: float = 0.0) -> MotivationFields:
        options = action_affordances(turns)
        af = unit_field(options, self.aff_sigma)
        # ST: each perceived resource, as strong as the drive it satisfies.
        st = self._stimulus(food_bearing, hunger_level)
        if water_bearing is not None:
            st = np.maximum(st, self._stimulus(water_bearing, thirst_level))
        dirs = [absolute_direction(heading_index, t) for t in options]
        re_tam = turn_bumps(options, [float(tam_weights[d]) for d in dirs], self.tam.re_sigma)
        re_wg = turn_bumps(options, [float(wg_expectations[d]) for d in dirs], self.wg.re_sigma)
        noise_tam = self.rng.uniform(0.0, self.a.noise_tam, N_CELLS)
        noise_wg = self.rng.uniform(0.0, self.a.noise_wg, N_CELLS)
        # A lesion cuts one learner's term from I, its noise with it; both are still drawn, so
        # an intact and a lesioned rat of one seed see the same noise elsewhere.
        cuts = self.cuts
        if "tam" in cuts:
            re_tam, noise_tam = np.zeros(N_CELLS), np.zeros(N_CELLS)
        if "wg" in cuts:
            re_wg, noise_wg = np.zeros(N_CELLS), np.zeros(N_CELLS)
        total = af + st + (re_tam + noise_tam) + (re_wg + noise_wg)
        allowed = allowed_cells(tuple(options)).copy()
        return MotivationFields(af, st, re_tam, re_wg, noise_tam, noise_wg, total, allowed)

    def _stimulus(self, bearing: float | None, level: float) -> np.ndarray:
        """A bump at the resource's bearing, of height gain x drive level (zeros: unseen)."""
        if bearing is None:
            return np.zeros(N_CELLS)
        centre = turn_to_cell(bearing)
        st = bump(centre, self.a.stimulus_sigma, self.a.stimulus_gain * level)
        if abs(abs(bearing) - 180.0) < 10.0:      # behind: code both ends
            other = centre + 72.0 if centre < 40 else centre - 72.0   # the same turn +-360
            st = np.maximum(st, bump(other, self.a.stimulus_sigma, self.a.stimulus_gain * level))
        return st


@dataclass(frozen=True)
class Action:
    """What ActionSelectionS decides."""

    winner_cell: int
    turn_deg: int           # relative turn, counter-clockwise positive, 180 = the way back
    direction: int          # new absolute heading index, 0..7 (45 degrees each, 0 = east)
    displacement_m: float


class ActionSelectionS:
    """Winner-take-all over I; the winner's turn, the new heading and the displacement."""

    def __init__(self, params: ActionParams) -> None:
        self.p = params

    def __call__(self, fields: MotivationFields, turns: list[int], clearances: dict[int, float],
                 heading_index: int, ahead: dict[int, tuple] | None = None) -> Action:
        masked = np.where(fields.allowed, fields.total, -np.inf)
        winner = int(np.argmax(masked))           # first max wins ties
        options = action_affordances(turns)
        turn = nearest_option(winner, options)
        direction = absolute_direction(heading_index, turn)
        room = clearances.get(turn, 0.0) - self.p.stop_distance
        step = min(self.p.step_length, room)
        if ahead and ahead.get(turn):
            # The look-ahead ends short of the walls it saw; ``room`` is measured against
            # walls run on into unseen sectors, which may close a mouth it sees open.
            step = settle(step, ahead[turn], turn)
        return Action(winner, turn, direction, step if step >= self.p.min_step else 0.0)


@lru_cache(maxsize=256)
def allowed_cells(options: tuple[int, ...]) -> np.ndarray:
    """The cells the winner may take among ``options``: two either side of each bump's centre
    (cached, read-only: the same few option sets recur)."""
    allowed = np.zeros(N_CELLS, dtype=bool)
    for t in options:
        for c in option_cells(t):
            allowed[max(c - 2, 0): c + 3] = True
    allowed.setflags(write=False)
    return allowed


def option_cells(turn: int) -> list[int]:
    """The cells at which a turn's bump is centred (the way back sits at both ends)."""
    return [TURN_CENTRES[180], TURN_CENTRES[-180]] if turn == 180 else [TURN_CENTRES[turn]]


def nearest_option(cell: int, options: list[int]) -> int:
    """The available turn whose bump is centred nearest to ``cell``."""
    return min(options, key=lambda t: min(abs(cell - c) for c in option_cells(t)))

