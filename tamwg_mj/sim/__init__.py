"""The physical world: MJCF generation (mjcf_builder) and the MuJoCo-backed World.

``cameras`` and ``observation`` are pure numpy (perception may import them without MuJoCo);
``_mujoco`` loads mujoco with a one-line error when its GL backend cannot load.
"""

import os

# Chosen before mujoco is imported: it picks (and loads) its GL backend at import time.
os.environ.setdefault("MUJOCO_GL", "egl")
