"""``tamwg drive``: both routes reach the food with no stall and little odometry drift."""

from __future__ import annotations

import json

import pytest

from tamwg_mj.cli import main
from tamwg_mj.commands.drive import legs
from tamwg_mj.config.maze import MazeConfig


def test_legs_cover_the_route():
    maze = MazeConfig()
    for route, sign in (("left", -1), ("right", 1)):
        cmds = legs(maze, route)
        assert all(abs(d) <= 0.5 + 1e-9 for _, _, d in cmds)
        north = sum(d for _, h, d in cmds if h == 90.0)
        along = sum(d for _, h, d in cmds if h != 90.0)
        junction = maze.layout_maze.place("junction")
        assert north == pytest.approx(junction.y - maze.start_pose[1])
        assert sign * along * (1 if route == "right" else -1) == pytest.approx(
            abs(maze.food_xy(route)[0]))
        assert [t for t, _, _ in cmds if t] == ["junction", "arm_end"]


@pytest.mark.parametrize("route", ["left", "right"])
def test_drive_reaches_food(route, tmp_path, capsys):
    assert main(["drive", "--route", route, "--out", str(tmp_path), "--no-images"]) == 0
    rec = json.loads((tmp_path / "drive.json").read_text())
    assert rec["reached"] and rec["stalls"] == 0 and rec["timeouts"] == 0
    assert rec["odom_error_m"] < 0.05 * rec["path_length_m"]
    assert rec["max_heading_error_deg"] < 5.0
    for key in ("final_pose", "goal", "path_length_m", "sim_time_s", "wall_time_s"):
        assert key in rec
    assert json.loads(capsys.readouterr().out)["reached"]


@pytest.mark.render
def test_drive_writes_views(tmp_path):
    import cv2

    assert main(["drive", "--route", "left", "--out", str(tmp_path)]) == 0
    for tag in ("start", "junction", "arm_end"):
        img = cv2.imread(str(tmp_path / f"views_{tag}.png"))
        assert img.shape == (120, 3 * 160, 3)


def test_route_through_a_radial_maze_and_a_bad_route(tmp_path, capsys):
    from tamwg_mj.commands.drive import route_places
    from tamwg_mj.config.loader import build

    radial = build(MazeConfig, {"preset": "radial", "posts": [{"x": 9.0, "y": 9.0}]})
    assert route_places(radial, "northeast") == ["south", "centre", "northeast"]
    cmds = legs(radial, "northeast")
    assert {round(h) for _, h, _ in cmds} == {90, 45}
    assert main(["drive", "--route", "up", "--out", str(tmp_path), "--no-images"]) == 2
    err = capsys.readouterr().err
    assert "not an arm end" in err and "left" in err and "Traceback" not in err
