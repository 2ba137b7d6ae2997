"""numpy's float remainder as a compiled function, for the kernels that fold angles
(``perception._kernels``, ``perception._compass_kernels``)."""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, nogil=True)
def np_mod(x: float, y: float) -> float:
    """``np.remainder`` of two floats (numpy's npy_divmod: fmod, then the divisor's sign)."""
    mod = np.fmod(x, y)
    if y == 0:
        return mod
    if mod != 0:
        if (y < 0) != (mod < 0):
            mod += y
    else:
        mod = np.copysign(0.0, y)
    return mod
