"""The generic feature detector layer and the paper's layers built from it [paper 3.4-3.14].

A FeatureDetectorLayer has 400 units in 5 neighbourhoods of 80 (a 20 x 20 grid, row-major).
Each input cell is connected at random to 50% of the units with a U(0, 1) weight, and each
unit's incoming weights sum to 1. At every step the units' linear activations compete inside
each neighbourhood: the 20 strongest, in rank order k = 0..19, output (20 - k)/20, the rest 0.
Learning is normalised Hebbian: a winner's weights from active inputs grow by the factor
(1 + rate * x_i * y_j), then the unit's weights are renormalised [reference 3].

For speed the weights are kept unnormalised with each unit's weight sum beside them; the
effective weight W_ij / sum_i W_ij is exactly the normalised weight, and only the weights from
active inputs to winning units are touched (the sums follow from the raw activations).
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from tamwg_mj.model.params import FDLParams

# A compiled stand-in for FeatureDetectorLayer's numpy step (tamwg_mj.accel):
# kernel(w, colsum, x_float32, hoods, winners, gain, rank_codes, learn, y_out) writes y_out and,
# when learning, updates w and colsum in place as __call__ below does (up to the summation
# order of the float32 activations). It does no bounds checks: the layer checks the shapes.
FdlKernel = Callable[..., None]


class FeatureDetectorLayer:
    """Competitive layer with normalised Hebbian learning."""

    def __init__(self, name: str, n_in: int, params: FDLParams, rng: np.random.Generator,
                 kernel: FdlKernel | None = None) -> None:
        self.name = name
        self.kernel = kernel
        self.n_in = n_in
        self.n_out = params.units
        self.hoods = params.neighbourhoods
        self.winners = params.winners
        self.rate = params.learning_rate
        mask = rng.random((n_in, self.n_out)) < params.connectivity
        weights = rng.random((n_in, self.n_out)) * mask
        # A unit with no connection at all (only possible for tiny inputs) gets one.
        for j in np.flatnonzero(weights.sum(axis=0) == 0):
            weights[rng.integers(n_in), j] = 1.0
        # Stored input-major (row i = input i's weights to every unit), float32: inputs are
        # sparse, so a step reads and updates only the rows of active inputs.
        self.w = weights.astype(np.float32)
        self.colsum = self.w.sum(axis=0, dtype=np.float64)
        rank_code = (self.winners - np.arange(self.winners)) / self.winners
        self._rank_codes = np.tile(rank_code, self.hoods)
        self._hood_offsets = (np.arange(self.hoods) * (self.n_out // self.hoods))[:, None]
        self._gain = (self.rate * self._rank_codes).astype(np.float32)
        self.output = np.zeros(self.n_out)

    def normalized_weights(self) -> np.ndarray:
        """The effective weights, (n_in, n_out): each unit's incoming weights sum to 1."""
        return self.w / self.colsum[None, :]

    def __call__(self, x: np.ndarray, learn: bool = True) -> np.ndarray:
        if self.kernel is not None:
            x32 = np.ascontiguousarray(x, dtype=np.float32).reshape(-1)   # (C order, as ravel)
            if x32.size != self.n_in:
                raise ValueError(f"{self.name}: {x32.size} inputs, the layer has {self.n_in}")
            y = np.zeros(self.n_out)
            self.kernel(self.w, self.colsum, x32, self.hoods, self.winners, self._gain,
                        self._rank_codes, bool(learn and self.rate > 0), y)
            self.output = y
            return y
        x = np.asarray(x, dtype=np.float32).ravel()
        active = np.flatnonzero(x > 0)
        if active.size == 0:
            # Nothing to detect (e.g. an unseen landmark): no unit fires, nothing is learned.
            # The reference's competition picked the first unit of each neighbourhood here.
            self.output = np.zeros(self.n_out)
            return self.output
        xa = x[active]
        rows = self.w[active]                       # (n_active, n_out), a copy
        raw = xa @ rows
        act = raw / self.colsum
        # Stable sort on -act: equal activations keep index order (the first max wins).
        order = np.argsort(-act.reshape(self.hoods, -1), axis=1, kind="stable")[:, : self.winners]
        winners = (order + self._hood_offsets).ravel()
        y = np.zeros(self.n_out)
        y[winners] = self._rank_codes
        if learn and self.rate > 0:
            gain = self._gain
            rows[:, winners] *= 1.0 + xa[:, None] * gain[None, :]
            self.w[active] = rows
            # Each winner's weight sum grows by rate * y_j * sum_i w_ij x_i: its raw activation.
            self.colsum[winners] += gain * raw[winners]
        self.output = y
        return y

    def state(self) -> dict[str, np.ndarray]:
        return {f"{self.name}.weights": self.w, f"{self.name}.colsum": self.colsum}

    def load_state(self, arrays: dict[str, np.ndarray]) -> None:
        w = arrays[f"{self.name}.weights"]
        if w.shape != self.w.shape:
            raise ValueError(f"{self.name}: saved weights have shape {w.shape}, "
                             f"the model expects {self.w.shape}")
        colsum = arrays[f"{self.name}.colsum"]
        if colsum.shape != self.colsum.shape:
            raise ValueError(f"{self.name}: saved weight sums have shape {colsum.shape}, "
                             f"the model expects {self.colsum.shape}")
        self.w = np.array(w, dtype=np.float32, order="C")
        self.colsum = np.array(colsum, dtype=float)


def similarity(a: np.ndarray, b: np.ndarray, total: float | None = None) -> float:
    """Min-overlap similarity sum(min(a, b)) / sum(b), in [0, 1] [reference 2a]; ``total``:
    float(np.sum(b)) when the caller keeps it (a stored pattern's sum does not change)."""
    if total is None:
        total = float(np.sum(b))
    if total <= 0:
        return 0.0
    return float(np.minimum(a, b).sum() / total)


def similarities(x: np.ndarray, stored: np.ndarray,
                 totals: np.ndarray | None = None) -> np.ndarray:
    """Min-overlap similarity of ``x`` to each row of ``stored`` (n, d); ``totals``:
    stored.sum(axis=1) when the caller keeps it."""
    if stored.shape[0] == 0:
        return np.zeros(0)
    if totals is None:
        totals = stored.sum(axis=1)
    overlap = np.minimum(stored, x[None, :]).sum(axis=1)
    if totals.min() > 0:        # no empty row (nor NaN): the rule below, in one numpy call
        return overlap / totals
    return np.where(totals > 0, overlap / np.where(totals > 0, totals, 1.0), 0.0)


class InputPCL:
    """Input to the place cell layer: walls, path-integration and landmark layers, 1200 units
    [paper 3.13], each part scaled by its gain (docs/model.md: why the walls part leads)."""

    def __init__(self, gains: tuple[float, float, float]) -> None:
        self.gains = gains

    def __call__(self, wfdl: np.ndarray, pifdl: np.ndarray, lfdl: np.ndarray) -> np.ndarray:
        gw, gp, gl = self.gains
        return np.concatenate([gw * wfdl, gp * pifdl, gl * lfdl])
