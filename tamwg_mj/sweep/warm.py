"""Imported once by the sweep's fork server (sweep/forked.py): everything a seed's run
imports, the numba kernels' compiled caches (the model's, the robot's drive loops and
perception's) and the config writer's comments (read from the source), so that each forked
seed starts warm. ``tamwg bench`` imports it too, so that its timed run starts as a sweep's
seed does: what a process pays once is start-up, not the run's.

Nothing here may stop the server: a module that fails to load here (no EGL for MuJoCo, no
numba) is loaded, and fails, in the seed that needs it, in that seed's own log, as it would in
a fresh interpreter; a Ctrl-C while the server starts is the sweep's to report.
"""

from __future__ import annotations

import gc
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
        # A run writes its config.toml first; the comments come from parsing the config
        # modules' source, 15 ms a process (cached).
        from tamwg_mj.config.dump import to_toml
        from tamwg_mj.config.run import load_run_config
        to_toml(load_run_config(None))
    except Exception:
        pass


try:
    _warm()
except BaseException:      # a KeyboardInterrupt as the server starts: the sweep reports it
    pass
# What is loaded now lives as long as the process: out of the collector's scans, a seed's
# full collections are ~1 ms, not ~50 (and forked seeds share those pages, as Python's gc
# documentation advises before a fork).
gc.freeze()
