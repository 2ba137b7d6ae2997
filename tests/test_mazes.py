"""Mazes as data: every preset (and a text layout) builds, compiles in MuJoCo, runs a trial,
and has the geometry and map the paper's rule predicts (rendering-free unless marked)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from tamwg_mj.config.loader import build
from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.config.maze_presets import PRESETS
from tamwg_mj.config.run import PhaseConfig, RunConfig, TrialConfig
from tamwg_mj.errors import ConfigError
from tamwg_mj.maze.polygons import strictly_inside

TEXT = """
###########
#A.......B#
#####.#####
#####.#####
#C...J...D#
#####.#####
#####.#####
#####S#####
###########
"""
# One entry per preset of the registry (the text preset with a layout), with the number of
# world-graph nodes the paper's rule gives after full exploration.
CASES = {
    "t": ({}, 7),
    "plus": ({"preset": "plus"}, 9),
    "multiple_t": ({"preset": "multiple_t", "junctions": 2, "base_length": 1.5,
                    "arm_length": 1.2}, 13),
    "multiple_t3": ({"preset": "multiple_t", "junctions": 3, "base_length": 1.2,
                     "arm_length": 1.0}, 19),
    "radial": ({"preset": "radial"}, 17),
    "text": ({"preset": "text", "layout": TEXT,
              "place_names": ["A=upper_left", "B=upper_right"]}, 13),
}


def ring_posts(table: dict) -> list[dict]:
    """Three posts just outside a maze's bounding box (any maze)."""
    probe = build(MazeConfig, {**table, "posts": [{"name": "far", "x": 50.0, "y": 50.0}]})
    x0, x1, y0, y1 = probe.layout_maze.bounds
    return [{"name": "red_post", "x": x0 - 0.3, "y": y1 + 0.9, "colour": "red"},
            {"name": "blue_post", "x": x1 + 0.3, "y": y1 + 0.9, "colour": "blue"},
            {"name": "yellow_post", "x": x1 + 0.3, "y": y0 + 0.4, "colour": "yellow"}]


def maze_of(name: str) -> MazeConfig:
    table, _ = CASES[name]
    return build(MazeConfig, {**table, "posts": ring_posts(table)})


def test_every_preset_has_a_case():
    import typing
    assert {c.get("preset", "t") for c, _ in CASES.values()} == set(PRESETS)
    hint = typing.get_type_hints(MazeConfig)["preset"]
    assert set(typing.get_args(hint)) == set(PRESETS)      # the config type names each one


@pytest.mark.parametrize("name", CASES)
def test_builds_compiles_and_runs_a_trial(name):
    import mujoco

    from tamwg_mj.runner.experiment import build_agent, make_world
    from tamwg_mj.runner.trial import run_trial
    from tamwg_mj.sim.mjcf_builder import build_xml

    maze = maze_of(name)
    cfg = RunConfig(maze=maze, world="kinematic",
                    phase=(PhaseConfig("habituation", 1, "none"),))
    model = mujoco.MjModel.from_xml_string(build_xml(cfg.maze, cfg.robot))
    assert model.ngeom > len(maze.layout_maze.walls)
    rec = run_trial(make_world(cfg), build_agent(cfg), maze, cfg.phase[0], TrialConfig(),
                    phase_trial=1, trial=1, start=maze.start_place)
    layout = maze.layout_maze
    assert rec.outcome == "arm_end" and rec.end_place in {p.name for p in layout.ends}
    assert rec.choice in layout.arms and rec.arms[0] == rec.choice
    assert rec.start == layout.start


@pytest.mark.parametrize("name", CASES)
def test_geometry(name):
    layout = maze_of(name).layout_maze
    walls = layout.walls
    starts = {(round(s[0], 6), round(s[1], 6)) for s in walls}
    ends = {(round(s[2], 6), round(s[3], 6)) for s in walls}
    assert starts == ends                            # closed loops
    for x0, y0, x1, y1 in walls:                     # free space on each face's left only
        length = math.hypot(x1 - x0, y1 - y0)
        nx, ny = -(y1 - y0) / length, (x1 - x0) / length
        mx, my = (x0 + x1) / 2, (y0 + y1) / 2
        assert layout.in_free_space(mx + 0.01 * nx, my + 0.01 * ny)
        assert not layout.in_free_space(mx - 0.01 * nx, my - 0.01 * ny)
    for p in layout.places:
        assert layout.inside(p.x, p.y, margin=0.11), p.name
        assert layout.region_at(p.x, p.y) is not None
    for end in layout.ends:
        assert layout.arm_at(end.x, end.y) == end.arm
        hx, hy = math.cos(math.radians(end.heading_deg)), math.sin(math.radians(end.heading_deg))
        assert layout.inside(end.x + 0.4 * hx, end.y + 0.4 * hy)     # faces out of its end
        assert not layout.inside(end.x - 0.4 * hx, end.y - 0.4 * hy)
    x0, x1, y0, y1 = layout.bounds
    assert not layout.inside(x0 - 0.1, y0 - 0.1) and not layout.in_free_space(x1 + 0.5, y1)
    assert layout.arm_at(x1 + 1.0, y1 + 1.0) is None


@pytest.mark.parametrize("name", CASES)
def test_expected_world_graph_nodes(name):
    from tamwg_mj.runner.summary import expected_nodes
    assert expected_nodes(RunConfig(maze=maze_of(name), phase=(PhaseConfig("h", 1),))) == \
        CASES[name][1]


@pytest.mark.parametrize("name", CASES)
def test_open_directions_along_a_line_are_those_point_by_point(name):
    from tamwg_mj.maze.rays import open_directions, open_directions_along
    maze = maze_of(name).layout_maze
    rng = np.random.default_rng(len(name))
    x0, x1, y0, y1 = maze.bounds
    xs, ys = rng.uniform(x0, x1, 60), rng.uniform(y0, y1, 60)
    depths = rng.uniform(0.1, 0.8, 8)
    for heading in (0, 3):
        assert open_directions_along(maze.walls, xs, ys, 0.12, depths, heading) == \
            [open_directions(maze.walls, x, y, 0.12, depths, heading) for x, y in zip(xs, ys)]
    assert open_directions_along(maze.walls, xs[:0], ys[:0], 0.12, depths) == []


@pytest.mark.parametrize("name", ["plus", "radial", "multiple_t"])
def test_kinematic_habituation_builds_the_expected_map(name):
    from tamwg_mj.runner.experiment import run_experiment
    from tamwg_mj.runner.summary import expected_nodes

    cfg = RunConfig(maze=maze_of(name), world="kinematic", seed=3,
                    phase=(PhaseConfig("habituation", 40, "none", until_all_arms=True),))
    import tempfile
    from pathlib import Path
    with tempfile.TemporaryDirectory() as tmp:
        summary = run_experiment(cfg, Path(tmp))
    hab = summary["phases"]["habituation"]
    assert hab["wg_nodes_end"] == hab["expected_wg_nodes"] == expected_nodes(cfg)
    assert hab["outcomes"]["timeout"] == 0


def test_radial_wall_boxes_stay_out_of_the_corridors():
    from tamwg_mj.sim.mjcf_builder import wall_boxes

    maze = maze_of("radial")
    layout = maze.layout_maze
    for (cx, cy, _), (hx, hy, _), quat in wall_boxes(maze):
        yaw = 0.0 if quat is None else 2 * math.atan2(quat[3], quat[0])
        c, s = math.cos(yaw), math.sin(yaw)
        for u in np.linspace(-1, 1, 9):
            for v in np.linspace(-1, 1, 5):
                x, y = cx + u * hx * c - v * hy * s, cy + u * hx * s + v * hy * c
                assert not any(strictly_inside(r.polygon, x, y, 1e-3) for r in layout.regions)


def test_text_layout_places_and_arms():
    layout = maze_of("text").layout_maze
    assert set(layout.arms) == {"upper_left", "upper_right", "C", "D", "S"}
    kinds = {p.name: p.kind for p in layout.places}
    assert kinds["J"] == "junction" and kinds["S"] == "end" and kinds["upper_left"] == "end"
    assert layout.place("S").heading_deg == 90.0


def _refused(table: dict, key: str, phases: list | None = None) -> None:
    data = {"maze": table}
    if phases is not None:
        data["phase"] = phases
    with pytest.raises(ConfigError, match=key):
        build(RunConfig, data)


BAD = {
    "no_start": ({"preset": "text", "layout": "#####\n#A.B#\n#####",
                  "posts": [{"x": 9.0, "y": 9.0}]}, "start"),
    "unreachable_arm": ({"preset": "text", "layout": "######\n#A..S#\n######\n#B..##\n######",
                         "posts": [{"x": 9.0, "y": 9.0}]}, "cannot be reached"),
    "corridor_narrower_than_robot": ({"corridor_width": 0.25}, "corridor_width"),
    "post_inside_wall": ({"posts": [{"x": 0.27, "y": 1.0}]}, r"posts\[0\]"),
    "open_area": ({"preset": "text", "layout": "#####\n#S..#\n##..#\n#####",
                   "posts": [{"x": 9.0, "y": 9.0}]}, "2 x 2"),
    "unknown_character": ({"preset": "text", "layout": "#S?#", "posts": [{"x": 9.0, "y": 9.0}]},
                          "unknown character"),
    "key_of_another_preset": ({"preset": "plus", "junctions": 3}, "junctions"),
    "radial_arms_off_the_compass": ({"preset": "radial", "arms": 3}, "2, 4 or 8"),
    "post_colour_unknown": ({"posts": [{"x": 9.0, "y": 9.0, "colour": "purple"}]}, "colour"),
    "too_many_posts": ({"posts": [{"x": 9.0 + k, "y": 9.0, "colour": c, "name": c} for k, c in
                                  enumerate(["red", "orange", "yellow", "cyan", "azure", "blue",
                                             "violet", "magenta", "rose"])]}, "1 to 8"),
}


@pytest.mark.parametrize("case", BAD)
def test_bad_layouts_are_refused(case):
    table, key = BAD[case]
    _refused(table, key, phases=[{"name": "h", "trials": 1}])


def test_protocol_places_are_checked():
    _refused({}, r"phase\[0\].food", [{"name": "h", "trials": 1, "food": "junction"}])
    _refused({}, "unknown place 'west'", [{"name": "h", "trials": 1, "food": "west"}])
    _refused({}, r"phase\[0\].start", [{"name": "h", "trials": 1, "start": "middle"}])
    _refused({"preset": "plus"}, "unknown place 'left'",
             [{"name": "h", "trials": 1, "food": "left"}])


def test_refusals_are_one_line_with_exit_2(tmp_path, capsys):
    from tamwg_mj.cli import main
    bad = tmp_path / "bad.toml"
    bad.write_text('[maze]\npreset = "text"\nlayout = "#S?#"\n')
    assert main(["config", "--config", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "unknown character" in err and "Traceback" not in err


def test_starts_cycle_and_draw_by_seed():
    from tamwg_mj.runner.experiment import trial_start

    maze = maze_of("plus")
    phase = PhaseConfig("p", 6, "none", start=("south", "north", "east"))
    cfg = RunConfig(maze=maze, phase=(phase,))
    assert [trial_start(cfg, phase, k, k) for k in range(1, 5)] == \
        ["south", "north", "east", "south"]
    drawn = dataclasses.replace(phase, start_order="random")
    draws = [trial_start(cfg, drawn, k, k) for k in range(1, 30)]
    assert set(draws) == {"south", "north", "east"}
    assert draws == [trial_start(cfg, drawn, k, k) for k in range(1, 30)]


def test_legacy_t_keys_give_the_old_maze():
    old = build(MazeConfig, {"base_length": 2.0, "arm_length": 1.5, "corridor_width": 0.5,
                             "start": [0.0, 0.25, 90.0]})
    assert old.start_pose == (0.0, 0.25, 90.0) == MazeConfig().start_pose
    assert old.food_xy("left") == (-1.5, 2.25) and old.food_xy("right") == (1.5, 2.25)
    moved = build(MazeConfig, {"food_left": [-1.2, 2.25]})
    assert moved.food_xy("left") == (-1.2, 2.25)
    with pytest.raises(ConfigError, match="food_left"):
        build(MazeConfig, {"preset": "plus", "food_left": [-1.2, 2.25]})


def test_phase_alias_until_both_arms():
    cfg = build(RunConfig, {"phase": [{"name": "h", "trials": 3, "until_both_arms": True}]})
    assert cfg.phase[0].until_all_arms
    with pytest.raises(ConfigError, match="old name"):
        build(RunConfig, {"phase": [{"name": "h", "trials": 3, "until_both_arms": True,
                                     "until_all_arms": False}]})


@pytest.mark.render
def test_eight_posts_in_eight_colours_are_told_apart():
    """The palette's colours render with their own hue and the detectors find each post."""
    from perception.compass import wrap_deg
    from perception.pipeline import perceive
    from tamwg_mj.config.robot import RobotConfig
    from tamwg_mj.sim.world import World
    from tamwg_mj.worlds.physics import scene_spec

    colours = ["red", "orange", "yellow", "cyan", "azure", "blue", "violet", "magenta"]
    spots = [(-2.3, 3.4), (-0.9, 3.6), (0.9, 3.6), (2.3, 3.4), (2.3, 1.1), (0.9, 0.6),
             (-0.9, 0.6), (-2.3, 1.1)]
    posts = [{"name": f"{c}_post", "x": x, "y": y, "colour": c} for c, (x, y) in zip(colours, spots)]
    maze = build(MazeConfig, {"posts": posts})
    robot = RobotConfig()
    pose = (0.0, 2.25, 90.0)
    with World(maze, robot) as world:
        world.place(pose)
        obs = world.observe(render=True)
    p = perceive(obs.images, obs.cameras, obs.ranges, obs.range_angles_deg,
                 scene_spec(maze, robot), axis_offset_deg=0.0)
    for post in maze.posts:
        true = wrap_deg(math.degrees(math.atan2(post.y - pose[1], post.x - pose[0])) - pose[2])
        if abs(true) > 150:            # in or near the 40-degree blind spot behind
            continue
        seen = p.landmark(post.colour)
        assert seen is not None, post.colour
        assert abs(wrap_deg(seen.bearing_deg - true)) < 2.0, post.colour
    assert {s.name for s in p.landmarks} <= set(colours)


@pytest.mark.parametrize("n_posts", [1, 8])
def test_the_landmark_schemas_size_themselves_to_the_posts(n_posts):
    from tamwg_mj.runner.experiment import build_agent, make_world
    from tamwg_mj.runner.trial import run_trial

    colours = ["red", "orange", "yellow", "cyan", "azure", "blue", "violet", "magenta"]
    posts = [{"name": c, "x": -3.0 + 0.8 * k, "y": 4.0, "colour": c}
             for k, c in enumerate(colours[:n_posts])]
    cfg = build(RunConfig, {"world": "kinematic", "maze": {"posts": posts},
                            "phase": [{"name": "h", "trials": 1}]})
    agent = build_agent(cfg)
    assert len(agent.LandmarksFDL) == n_posts and agent.LandmarksL.n_in == 400 * n_posts
    seen = []
    run_trial(make_world(cfg), agent, cfg.maze, cfg.phase[0], TrialConfig(), phase_trial=1,
              trial=1, start="base", on_step=lambda s, d, a: seen.append(d.diagnostics["lPS"]))
    assert seen[0].shape == (n_posts, 160) and seen[0].any()


@pytest.mark.render
@pytest.mark.parametrize("name", CASES)
def test_every_preset_renders(name):
    from tamwg_mj.sim.world import World

    maze = maze_of(name)
    with World(maze, RunConfig(maze=maze, phase=(PhaseConfig("h", 1),)).robot) as world:
        images = world.observe(render=True).images
        top = world.render_overview(160, 160)
    assert set(images) == {"cam_front", "cam_left", "cam_right"}
    assert all(img.std() > 5 for img in images.values())      # walls and floor, not blank
    assert top.std() > 5
