"""Shared fixtures: one MuJoCo World per test module (compiling it costs ~50 ms)."""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("LP_NUM_THREADS", "0")
os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402,F401  (now, with EGL: CLI runs with --no-images would disable GL)
import pytest  # noqa: E402


@pytest.fixture(scope="module")
def world():
    from tamwg_mj.sim.world import World

    with World() as w:
        yield w


@pytest.fixture
def write_toml(tmp_path):
    """Write TOML text to a file in tmp_path and return its path."""

    def _write(text: str, name: str = "cfg.toml"):
        path = tmp_path / name
        path.write_text(text, encoding="utf-8")
        return path

    return _write
