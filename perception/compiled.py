"""Loading the compiled perception kernels (``perception._kernels``), and holding Ctrl-C while
numba loads any kernel (the model's ``tamwg_mj.accel`` uses the same guard).

The kernels compute what the numpy code beside each call computes, bit for bit; the numpy code
stays as the reference (``USE_KERNELS = False`` runs it; tests/test_perception_kernels.py
compares the two).
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading
from collections.abc import Iterator
from types import ModuleType

USE_KERNELS = True
_KERNELS: ModuleType | None = None
_UNAVAILABLE: list[str] = []      # why the kernels could not load, once they could not
_LOAD_LOCK = threading.Lock()


def kernels() -> ModuleType | None:
    """``perception._kernels``, loaded on first use (importing numba takes ~0.4 s, which a
    command that never perceives should not pay); None when ``USE_KERNELS`` is off or they
    cannot load here (say, numba finds no writable cache folder): then the numpy reference
    runs, with the same results, after one line on stderr that says why."""
    global _KERNELS
    if not USE_KERNELS or _UNAVAILABLE:
        return None
    if _KERNELS is None:
        with _LOAD_LOCK, sigint_held():
            if _KERNELS is None and not _UNAVAILABLE:
                _load()
    return _KERNELS


def _load() -> None:
    global _KERNELS
    try:
        from perception import _kernels
        from perception.pipeline import warm_up
        _KERNELS = _kernels
        warm_up()              # every kernel loaded now: the first decision costs no more
    except Exception as exc:   # numba's own errors have no common base
        _KERNELS = None
        _UNAVAILABLE.append(f"{type(exc).__name__}: {exc}".splitlines()[0])
        print(f"perception: compiled kernels unavailable ({_UNAVAILABLE[0]}); the numpy code "
              "runs instead (the same results, slower); a writable NUMBA_CACHE_DIR may fix "
              "it", file=sys.stderr, flush=True)


@contextlib.contextmanager
def sigint_held() -> Iterator[None]:
    """SIGINT blocked in the main thread while the block runs; a pending one is delivered, as
    KeyboardInterrupt, right after. numba compiles and loads its cache through ctypes
    callbacks, where a Ctrl-C would only print "Exception ignored" with a traceback."""
    main = threading.current_thread() is threading.main_thread() and \
        hasattr(signal, "pthread_sigmask")
    if main:
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        if main:
            signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
