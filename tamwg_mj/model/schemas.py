"""Perceptual schemas: AffordancesPS, WallsPS, LandmarksPS and DynamicRL [paper 3.3, 3.6, 3.8, 3.10].

An 80-cell linear schema codes turns from +180 (cell 4, turning left all the way round) through
0 (cell 40) to -180 (cell 76), 9 cells per 45 degrees, so that the nine turns of an eight-arm
maze fall on cells 4, 13, ..., 76 [reference 5, POS_GAUSS]. Positive turns are to the left.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from perception.compass import snap_turn
from tamwg_mj.model.params import N_CELLS, SchemaParams

CELLS = np.arange(N_CELLS, dtype=float)
TURN_CENTRES = {t: 4 + (180 - t) // 5 for t in range(-180, 181, 45)}   # turn deg -> cell


def turn_to_cell(turn_deg: float) -> float:
    """The (fractional) cell that codes a turn in degrees, +180 -> 4, 0 -> 40, -180 -> 76."""
    return 4.0 + (180.0 - float(turn_deg)) / 5.0


def cell_to_turn(cell: float) -> float:
    """Inverse of turn_to_cell."""
    return 180.0 - (float(cell) - 4.0) * 5.0


# Gaussian tails below this are cut to 0, as the reference cuts its 2-D bump [reference 3]:
# inactive cells then neither drive nor teach a feature detector layer (and cost nothing).
TAIL_CUT = 0.01


def gaussian(cells: np.ndarray, centre: float | np.ndarray, sigma: float) -> np.ndarray:
    g = np.exp(-((cells - centre) ** 2) / (2.0 * sigma * sigma))
    g[g < TAIL_CUT] = 0.0
    return g


def bump(centre: float, sigma: float, height: float = 1.0) -> np.ndarray:
    """A Gaussian of ``height`` at ``centre`` over the 80 cells (tails cut)."""
    return height * gaussian(CELLS, centre, sigma)


@lru_cache(maxsize=256)
def _unit_bump(turn: float, sigma: float) -> np.ndarray:
    """The unit Gaussian of one turn (both ends for the way back), cached: the same few turns
    recur at every step."""
    if abs(abs(turn) - 180.0) < 1e-6:
        out = bump(TURN_CENTRES[180], sigma) + bump(TURN_CENTRES[-180], sigma)
    else:
        out = bump(turn_to_cell(turn), sigma)
    out.setflags(write=False)
    return out


@lru_cache(maxsize=256)
def _unit_field(turns: tuple[float, ...], sigma: float) -> np.ndarray:
    """``turn_bumps`` of unit heights clipped to [0, 1], cached (read-only): the affordance
    fields of AffordancesPS and MotivationalS come from a few turn sets."""
    out = np.clip(turn_bumps(list(turns), [1.0] * len(turns), sigma), 0.0, 1.0)
    out.setflags(write=False)
    return out


def unit_field(turns: list[float] | tuple[float, ...], sigma: float) -> np.ndarray:
    """clip(turn_bumps(turns, [1.0] * len(turns), sigma), 0, 1), a fresh array (from a cache
    of the very same computation)."""
    return _unit_field(tuple(float(t) for t in turns), float(sigma)).copy()


def turn_bumps(turns: list[float], heights: list[float], sigma: float) -> np.ndarray:
    """Sum of Gaussians at each turn's cell; a 180 turn is coded at both ends (+180 and -180)."""
    out = np.zeros(N_CELLS)
    for turn, h in zip(turns, heights):
        out += h * _unit_bump(float(turn), float(sigma))
    return out


class AffordancesPS:
    """Affordances perceptual schema: one bump per available turn [paper 2.1, Fig. 2]."""

    def __init__(self, params: SchemaParams) -> None:
        self.sigma = params.affordance_sigma

    def __call__(self, turns: tuple[float, ...]) -> np.ndarray:
        return unit_field(sorted({snap_turn(t) for t in turns}), self.sigma)


class WallsPS:
    """Walls perceptual schema: the complement of the affordances schema [paper 3.6]."""

    def __call__(self, aps: np.ndarray) -> np.ndarray:
        # maximum then minimum: np.clip's values (a sign of zero aside, which 1 - x drops), at
        # half its call cost.
        return 1.0 - np.minimum(np.maximum(aps, 0.0), 1.0)


class LandmarksPS:
    """One 160-cell schema per landmark: 80 cells of bearing, 80 of distance [paper 3.10].

    Bearing +180..-180 maps onto cells 2..78 and distance 0..max onto cells 82..158, each coded
    by a Gaussian [reference 3, LPS]; an unseen landmark gives all zeros.
    """

    def __init__(self, params: SchemaParams, names: tuple[str, ...]) -> None:
        self.sigma = params.landmark_sigma
        self.max_distance = params.landmark_max_distance
        self.names = names
        self._cells = np.arange(2 * N_CELLS, dtype=float)

    def centres(self, bearing_deg: float, distance_m: float) -> tuple[float, float]:
        """The (bearing, distance) cells of a sighting's two Gaussians."""
        a = (180.0 - bearing_deg) / 360.0
        d = min(max(distance_m / self.max_distance, 0.0), 1.0)
        return 2.0 + 76.0 * a, N_CELLS + 2.0 + 76.0 * d

    def one(self, bearing_deg: float, distance_m: float) -> np.ndarray:
        ca, cd = self.centres(bearing_deg, distance_m)
        return gaussian(self._cells, ca, self.sigma) + gaussian(self._cells, cd, self.sigma)

    def __call__(self, sightings: dict[str, tuple[float, float]]) -> np.ndarray:
        """``sightings``: name -> (bearing, distance); returns (n_landmarks, 160): each seen
        landmark's row is ``one``'s, all rows' Gaussians computed in one broadcast (the same
        elementwise operations, a few numpy calls instead of a dozen per landmark)."""
        out = np.zeros((len(self.names), 2 * N_CELLS))
        seen = [k for k, name in enumerate(self.names) if name in sightings]
        if seen:
            ca, cd = zip(*(self.centres(*sightings[self.names[k]]) for k in seen))
            g = gaussian(self._cells[None, :], np.array(ca + cd)[:, None], self.sigma)
            out[seen] = g[:len(seen)] + g[len(seen):]
        return out


class DynamicRL:
    """Dynamic remapping layer: a 2-D schema of the anchor's position [paper 3.8].

    The grid spans the environment's bounding box; at each trial the anchor (the start) is set
    from its absolute position, then shifted opposite to every movement of the rat.
    """

    def __init__(self, params: SchemaParams, bounds: tuple[float, float, float, float]) -> None:
        self.n = params.drl_size
        self.sigma = params.drl_sigma
        xmin, xmax, ymin, ymax = bounds
        margin = 5
        self.scale = max(xmax - xmin, ymax - ymin) / (self.n - 2 * margin)  # m per cell
        self.origin = (xmin, ymin)
        self.margin = margin
        self.anchor = np.zeros(2)           # (row, col), fractional
        self._cells = np.arange(self.n, dtype=float)

    def reset(self, start_xy: tuple[float, float]) -> None:
        """Anchor at the rat's absolute start position (a new trial)."""
        x, y = start_xy
        self.anchor = np.array([self.margin + (y - self.origin[1]) / self.scale,
                                self.margin + (x - self.origin[0]) / self.scale])

    def move(self, dx: float, dy: float) -> None:
        """The rat moved by (dx, dy) m: the anchor moves the opposite way, mirrored in the grid.

        Coding the anchor's offset mirrored keeps the bump inside the grid for every place of the
        maze; what matters is that each place gets its own bump.
        """
        self.anchor = self.anchor + np.array([dy, dx]) / self.scale

    def __call__(self) -> np.ndarray:
        r0, c0 = self.anchor
        s2 = 2.0 * self.sigma * self.sigma
        # The 2-D Gaussian is separable: an outer product of two 1-D ones.
        out = np.outer(np.exp(-((self._cells - r0) ** 2) / s2),
                       np.exp(-((self._cells - c0) ** 2) / s2))
        out[out < TAIL_CUT] = 0.0
        return out.ravel()

