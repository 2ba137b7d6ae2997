"""Imported once by the sweep's fork server (sweep/forked.py): everything a seed's run
imports, and the numba kernels' compiled caches (the model's, the robot's drive loops and
perception's), so that each forked seed starts warm.

Nothing here may stop the server: a module that fails to load here (no EGL for MuJoCo, no
numba) is loaded, and fails, in the seed that needs it, in that seed's own log, as it would in
a fresh interpreter; a Ctrl-C while the server starts is the sweep's to report.
"""

from __future__ import annotations

import importlib

MODULES = ("numpy", "cv2", "perception.pipeline", "tamwg_mj.api", "tamwg_mj.runner.experiment",
           "tamwg_mj.worlds.kinematic", "tamwg_mj.sweep.worker", "tamwg_mj.sim.mjcf_builder",
           "tamwg_mj.sim.world", "tamwg_mj.worlds.physics")


def _warm() -> None:
    for name in MODULES:
        try:
            importlib.import_module(name)
        except Exception:
            pass
    try:
        from tamwg_mj.accel import fdl_kernel
        fdl_kernel("numba")
    except Exception:
        pass
    try:
        from tamwg_mj.sim.compiled_executor import warm_up
        warm_up()
    except Exception:
        pass
    try:
        from perception.compiled import kernels
        kernels()
    except Exception:
        pass
    try:
        from tamwg_mj.runner.summary import package_versions
        package_versions()
    except Exception:
        pass


try:
    _warm()
except BaseException:      # a KeyboardInterrupt as the server starts: the sweep reports it
    pass
