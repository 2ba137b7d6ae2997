"""Bad maze/robot inputs: the CLI prints one line naming the key and exits with code 2."""

from __future__ import annotations

import pytest

from tamwg_mj.cli import main
from tamwg_mj.config import MazeConfig, PostConfig, build
from tamwg_mj.config.robot import RobotConfig
from tamwg_mj.errors import ConfigError

POSTS = """
[[maze.posts]]
name = "a"
x = -1.9
y = 3.4
colour = "{c0}"
[[maze.posts]]
name = "b"
x = {bx}
y = {by}
colour = "{c1}"
[[maze.posts]]
name = "c"
x = 1.1
y = 0.4
colour = "yellow"
"""


def posts(c0="red", c1="blue", bx=1.9, by=3.4) -> str:
    return POSTS.format(c0=c0, c1=c1, bx=bx, by=by)


BAD = {
    "arm_shorter_than_robot": ("[maze]\narm_length = 0.2\n", "arm_length"),
    "corridor_narrower_than_robot": ("[maze]\ncorridor_width = 0.2\n", "corridor_width"),
    "post_inside_maze": ("[maze]\n" + posts(bx=0.0, by=1.0), "posts[1]"),
    "post_inside_wall": ("[maze]\n" + posts(bx=0.27, by=1.0), "posts[1]"),
    "duplicate_post_colour": ("[maze]\n" + posts(c1="red"), "posts[1].colour"),
    "unknown_colour": ("[maze]\n" + posts(c1="purple"), "colour"),
    "food_colour_for_post": ("[maze]\n" + posts(c1="green"), "colour"),
    "unknown_key": ("[maze]\narm_lenght = 1.0\n", "did you mean 'arm_length'"),
    "wrong_type": ("[maze]\narm_length = \"long\"\n", "maze.arm_length"),
    "typo_table": ("[mazes]\narm_length = 1.0\n", "did you mean 'maze'"),
    "robot_wheels_stick_out": ("[robot]\nwheel_base = 0.3\n", "robot.wheel_base"),
    "robot_rays_hit_wheels": ("[robot]\nrange_height_m = 0.05\n", "robot.range_height_m"),
    "controller_negative_gain": ("[controller]\nturn_kp = -1.0\n", "controller.turn_kp"),
    "not_toml": ("[maze\n", "not valid TOML"),
}


@pytest.mark.parametrize("command", ["build-assets", "drive"])
@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_config_exits_2_with_one_line(case, command, write_toml, tmp_path, capsys):
    text, needle = BAD[case]
    cfg = write_toml(text)
    extra = ["--route", "left", "--no-images"] if command == "drive" else []
    code = main([command, "--config", str(cfg), "--out", str(tmp_path / "out"), *extra])
    err = capsys.readouterr().err
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("tamwg: error: ")
    assert needle in lines[0]
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_missing_config_file(tmp_path, capsys):
    assert main(["build-assets", "--config", str(tmp_path / "nope.toml")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not found" in err[0]


def test_one_config_file_serves_every_command(tmp_path):
    """build-assets and drive read the same run config as tamwg run (its maze, robot and
    controller tables), so the full default config is accepted as it is."""
    from pathlib import Path

    cfg = Path(__file__).resolve().parent.parent / "configs" / "default.toml"
    out = tmp_path / "m.xml"
    assert main(["build-assets", "--config", str(cfg), "--out", str(out)]) == 0
    assert out.read_text().startswith("<mujoco")


def test_direct_validation():
    with pytest.raises(ConfigError, match="corridor_width"):
        MazeConfig(corridor_width=-0.1)
    with pytest.raises(ConfigError, match="colour"):
        PostConfig(colour="purple")
    with pytest.raises(ConfigError, match="control_period"):
        RobotConfig(control_period=0.003)
    assert build(RobotConfig, {"camera_width": 320}).camera_width == 320
