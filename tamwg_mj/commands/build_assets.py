"""``tamwg build-assets``: regenerate the committed MJCF asset from the (default) configs."""

from __future__ import annotations

import argparse
from pathlib import Path

from tamwg_mj.config.run import load_run_config
from tamwg_mj.errors import UserError
from tamwg_mj.files import atomic_write_bytes, check_target


def default_out() -> Path:
    """The installed asset (the repo's assets/mjcf/tmaze.xml in an editable install)."""
    from tamwg_mj.sim.assets import DEFAULT_MJCF, mjcf_dir
    return Path(str(mjcf_dir())) / DEFAULT_MJCF


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("build-assets", help="regenerate assets/mjcf/tmaze.xml",
                              description="Write the T-maze + robot MJCF generated from the "
                              "configs (defaults: the committed asset).")
    p.add_argument("--config", help="TOML file with [maze] / [robot] tables")
    p.add_argument("--out", type=Path, default=None,
                   help="output file (default: the package's assets/mjcf/tmaze.xml)")
    p.add_argument("--force", action="store_true",
                   help="overwrite --out even when it is not an MJCF file tamwg wrote")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import os
    import sys

    if "mujoco" not in sys.modules:
        os.environ["MUJOCO_GL"] = "disable"  # compiling needs no GL libraries
    from tamwg_mj.sim._mujoco import mujoco
    from tamwg_mj.sim.mjcf_builder import build_xml

    from tamwg_mj.config.maze import MazeConfig
    from tamwg_mj.config.robot import RobotConfig

    cfg = load_run_config(args.config)
    maze, robot = cfg.maze, cfg.robot
    if args.out is None and (maze != MazeConfig() or robot != RobotConfig()):
        raise UserError("the committed asset is built from the default configs; give --out "
                        "to write the MJCF of a custom --config elsewhere")
    xml = build_xml(maze, robot)
    try:
        mujoco.MjModel.from_xml_string(xml)
    except ValueError as exc:  # a generator bug, not a user error: keep the message short
        raise UserError(f"generated MJCF does not compile: {str(exc).splitlines()[0]}") from None
    out = args.out or default_out()
    check_target(out, "mjcf", args.force)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_bytes(out, xml.encode("utf-8"))
    except OSError as exc:
        raise UserError(f"cannot write '{out}': {exc.strerror}; pass a writable --out") from None
    print(f"wrote {out} ({len(xml)} bytes)")
    return 0
