"""pyproject's explicit package list matches the packages on disk; assets ship in the wheel."""

from __future__ import annotations

import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SKIP = {"tests", "build", "dist", ".venv", "runs", "out"}


def _disk_packages(cfg) -> set[str]:
    mapped = {v: k for k, v in cfg["package-dir"].items()}   # folder -> package name
    found = set()
    for init in ROOT.rglob("__init__.py"):
        rel = init.parent.relative_to(ROOT)
        if rel.parts[0] in SKIP or rel.parts[0].startswith(".") or "egg-info" in rel.parts[0]:
            continue
        top = rel.parts[0]
        if top in mapped:
            found.add(".".join([mapped[top], *rel.parts[1:]]))
        else:
            found.add(".".join(rel.parts))
    return found


def test_packages_list_equals_packages_on_disk():
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(cfg["packages"])
    on_disk = _disk_packages(cfg)
    assert on_disk - listed == set(), "packages on disk missing from pyproject's list"
    assert listed - on_disk == set(), "listed packages without an __init__.py on disk"


def test_assets_ship_as_package_data():
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert cfg["package-dir"]["tamwg_mj.assets"] == "assets"
    patterns = cfg["package-data"]["tamwg_mj.assets"]
    assert any(Path("mjcf/tmaze.xml").match(p) for p in patterns)
    assert (ROOT / "assets" / "mjcf" / "tmaze.xml").is_file()


def test_assets_found_through_importlib_resources():
    from tamwg_mj.sim.assets import DEFAULT_MJCF, mjcf_dir

    assert (mjcf_dir() / DEFAULT_MJCF).is_file()
