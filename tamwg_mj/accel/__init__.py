"""Compiled kernels for the model's hot loops, kept outside the pure-numpy model core.

The core (``tamwg_mj.model``) is the reference: it imports nothing but numpy and defines what
each kernel must compute. A kernel here computes the same thing faster and is injected by the
runner (``fdl_backend`` in the run config); tests check it against the reference.
"""

from __future__ import annotations

import importlib.util

import numpy as np

from perception.compiled import sigint_held
from tamwg_mj.config.run import FDL_BACKENDS
from tamwg_mj.errors import UserError
from tamwg_mj.model.fdl import FdlKernel

_NO_NUMBA = ("fdl_backend = \"numba\" needs numba ({why}); install it with 'pip install numba' "
             "or set fdl_backend = \"numpy\"")


def check_backend(backend: str) -> None:
    """Fail before a command writes anything when ``backend`` cannot run here (cheap: it
    looks for numba without importing it)."""
    if backend == "numba" and importlib.util.find_spec("numba") is None:
        raise UserError(_NO_NUMBA.format(why="it is not installed"))


def fdl_kernel(backend: str) -> FdlKernel | None:
    """The feature detector kernel for ``backend``; None means the core's numpy code."""
    if backend == "numpy":
        return None
    if backend != "numba":
        raise UserError(f"fdl_backend = {backend!r}: must be one of {', '.join(FDL_BACKENDS)}")
    with sigint_held():            # (numba's loading would swallow a Ctrl-C)
        try:
            from tamwg_mj.accel.fdl_numba import fdl_step
        except ImportError as exc:
            raise UserError(_NO_NUMBA.format(why=exc)) from None
        except RuntimeError as exc:        # numba found no writable folder for its cache
            raise UserError(f"fdl_backend = \"numba\" cannot load its kernel here "
                            f"({str(exc).splitlines()[0]}); give numba a writable "
                            "NUMBA_CACHE_DIR or set fdl_backend = \"numpy\"") from None
        _warm_up(fdl_step)
    return fdl_step


def _warm_up(kernel: FdlKernel) -> None:
    """Compile (or load from numba's cache) now, with the argument types the layers pass, so
    that the first model step costs what the others do."""
    w = np.ones((2, 5), dtype=np.float32)
    kernel(w, w.sum(axis=0, dtype=np.float64), np.ones(2, dtype=np.float32), 1, 1,
           np.ones(1, dtype=np.float32), np.ones(1), True, np.zeros(5))
