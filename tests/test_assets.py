"""The committed MJCF asset: it compiles, it is the generator's output, it is found."""

from __future__ import annotations

import mujoco
import pytest

from tamwg_mj.cli import main
from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.config.robot import RobotConfig
from tamwg_mj.errors import UserError
from tamwg_mj.sim import assets
from tamwg_mj.sim.mjcf_builder import build_xml


def test_committed_asset_equals_generator_output():
    committed = assets.read_default_xml()
    assert committed == build_xml(MazeConfig(), RobotConfig()), (
        "assets/mjcf/tmaze.xml is stale: run `tamwg build-assets`")


def test_generator_is_deterministic_and_compiles():
    xml = build_xml()
    assert xml == build_xml()
    model = mujoco.MjModel.from_xml_string(xml)
    for name in ("cam_front", "cam_left", "cam_right"):
        assert model.cam_resolution[model.camera(name).id].tolist() == [160, 120]
    assert model.nu == 2


def test_look_settings():
    xml = build_xml()
    assert 'offsamples="0"' in xml
    assert 'castshadow="false"' in xml
    assert 'reflectance="0"' in xml
    assert "skybox" not in xml


def test_custom_config_compiles():
    maze = MazeConfig(base_length=1.5, arm_length=1.0, corridor_width=0.6)
    robot = RobotConfig(range_rays=48, range_cameras=6, camera_width=80, camera_height=60)
    model = mujoco.MjModel.from_xml_string(build_xml(maze, robot))
    assert model.nsensordata == 2 + 3 + 48


def test_missing_asset_says_build_assets(monkeypatch, tmp_path):
    monkeypatch.setattr(assets, "mjcf_dir", lambda: tmp_path)
    with pytest.raises(UserError, match="tamwg build-assets"):
        assets.read_default_xml()


def test_build_assets_writes_generator_output(tmp_path, capsys):
    out = tmp_path / "tmaze.xml"
    assert main(["build-assets", "--out", str(out)]) == 0
    assert out.read_text() == build_xml()


def test_build_assets_refuses_to_overwrite_default_with_custom(write_toml, capsys):
    cfg = write_toml("[maze]\narm_length = 1.2\n")
    assert main(["build-assets", "--config", str(cfg)]) == 2
    assert "--out" in capsys.readouterr().err
