"""The feature detector layer step as one compiled loop (numba).

It computes what ``FeatureDetectorLayer`` computes in numpy [reference 3]: linear activations
from the active inputs, a stable top-``winners`` per neighbourhood (the first max wins ties),
rank-coded outputs, and normalised Hebbian learning on the (active input, winner) weights
with each winner's weight sum grown by ``rate * y_j * raw_j``. In numpy these are a dozen
array passes per layer; here they are one pass over the active rows, which is what brings a
model step under 1 ms. Only the activation sums may differ from numpy's BLAS in the last
float32 bit (summation order). The caller checks the shapes (there are no bounds checks here).
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, nogil=True, error_model="numpy")
def fdl_step(w: np.ndarray, colsum: np.ndarray, x: np.ndarray, hoods: int, winners: int,
             gain: np.ndarray, codes: np.ndarray, learn: bool, y: np.ndarray) -> None:
    """One step of a layer: writes ``y`` and, with ``learn``, updates ``w`` and ``colsum``."""
    n_in, n_out = w.shape
    size = n_out // hoods
    active = np.empty(n_in, np.int64)
    n_active = 0
    for i in range(n_in):
        if x[i] > 0:
            active[n_active] = i
            n_active += 1
    y[:] = 0.0
    if n_active == 0:
        return                      # no input: no unit fires, nothing is learned
    raw = np.zeros(n_out, np.float32)
    for k in range(n_active):
        i = active[k]
        xi = x[i]
        for j in range(n_out):
            raw[j] += xi * w[i, j]
    won = np.empty(hoods * winners, np.int64)
    best = np.empty(winners, np.float64)
    for h in range(hoods):
        first = h * winners
        count = 0
        for u in range(size):
            j = h * size + u
            a = raw[j] / colsum[j]
            if a != a:
                a = -np.inf         # NaN ranks last, as in numpy's sort (never met in a run)
            # Insertion into the descending list; only a strictly larger value moves up, so
            # equal activations keep index order, as numpy's stable argsort does.
            if count < winners:
                p = count
                count += 1
            elif a > best[winners - 1]:
                p = winners - 1
            else:
                continue
            while p > 0 and a > best[p - 1]:
                best[p] = best[p - 1]
                won[first + p] = won[first + p - 1]
                p -= 1
            best[p] = a
            won[first + p] = j
    for r in range(hoods * winners):
        y[won[r]] = codes[r]
    if not learn:
        return
    one = np.float32(1.0)
    for k in range(n_active):
        i = active[k]
        xi = x[i]
        for r in range(hoods * winners):
            w[i, won[r]] *= one + xi * gain[r]
    for r in range(hoods * winners):
        j = won[r]
        colsum[j] += np.float32(gain[r] * raw[j])
