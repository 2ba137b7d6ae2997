"""Import mujoco; a GL backend that cannot load becomes a one-line UserError."""

from __future__ import annotations

import os

import tamwg_mj.sim  # noqa: F401  (MUJOCO_GL=egl unless set)
from tamwg_mj.errors import UserError

try:
    import mujoco
except ImportError:
    raise
except Exception as exc:  # e.g. MUJOCO_GL=egl/osmesa whose system libraries are missing
    raise UserError(
        f"mujoco could not load its GL backend (MUJOCO_GL={os.environ.get('MUJOCO_GL')}: "
        f"{type(exc).__name__}); install libegl1 and libgl1-mesa-dri (apt-get install "
        "libegl1 libgl1-mesa-dri), or run without rendering: MUJOCO_GL=disable with "
        "`tamwg drive --no-images`, or a run config with [perception] cameras = false") from None

__all__ = ["mujoco"]
