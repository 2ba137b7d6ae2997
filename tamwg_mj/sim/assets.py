"""Locate the committed MJCF assets (package ``tamwg_mj.assets``, folder assets/ in the repo)."""

from __future__ import annotations

from importlib import resources
from importlib.resources.abc import Traversable

from tamwg_mj.errors import UserError

DEFAULT_MJCF = "tmaze.xml"


def mjcf_dir() -> Traversable:
    """The ``mjcf`` folder of the installed assets package (editable install or wheel)."""
    try:
        return resources.files("tamwg_mj.assets") / "mjcf"
    except ModuleNotFoundError:
        raise UserError("package tamwg_mj.assets is not installed: reinstall tamwg-mj "
                        "(pip install -e .)") from None


def read_default_xml(name: str = DEFAULT_MJCF) -> str:
    """Text of a committed MJCF asset; missing -> UserError that says how to build it."""
    path = mjcf_dir() / name
    if not path.is_file():
        raise UserError(f"MJCF asset '{name}' not found in tamwg_mj.assets/mjcf: run "
                        "`tamwg build-assets` to generate it")
    return path.read_text(encoding="utf-8")
