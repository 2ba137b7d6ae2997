"""Property tests over configs: every invalid config is refused with one line and exit code 2
(no traceback); every valid one starts (its MJCF compiles, the model takes a trial)."""

import dataclasses
import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tamwg_mj.cli import main
from tamwg_mj.config.dump import iter_keys, to_toml, toml_value
from tamwg_mj.config.run import PhaseConfig, load_run_config
from tamwg_mj.errors import UserError

DEFAULT = load_run_config()
KEYS = [k for k, _, _ in iter_keys(DEFAULT) if "[]" not in k]
VALUES = st.one_of(
    st.sampled_from([-1.0, 0.0, 0.05, 0.3, 0.9, 1.0, 2.5, 40.0, -3, 0, 1, 2, 7, 500]),
    st.floats(min_value=-5, max_value=10, allow_nan=False),
    st.integers(min_value=-5, max_value=50),
    st.booleans(),
    st.sampled_from(["", "left", "red", "physics", "kinematic", "none", "purple"]),
    st.lists(st.floats(min_value=-3, max_value=4, allow_nan=False), max_size=3),
    # Non-finite and huge numbers, and strings MJCF, TOML or a terminal could choke on.
    st.sampled_from([math.inf, -math.inf, math.nan, 1e300, -1e300, 10**18, -10**18, 2**62]),
    st.sampled_from(["a\nb", "\x00", "tab\t", "\x1b[31m", "x" * 5000, "floor", "wall_0",
                     "a/b", " padded ", "\u2028", "ünï"]),
    st.text(max_size=12),
)


def _toml_with(edits: dict[str, object]) -> str:
    """TOML text of the defaults with ``edits`` (dotted keys) written over them."""
    tables: dict[str, dict[str, object]] = {}
    for key, value in edits.items():
        table, _, name = key.rpartition(".")
        tables.setdefault(table, {})[name] = value
    lines = []
    for name, value in tables.pop("", {}).items():
        lines.append(f"{name} = {toml_value(value)}")
    for table, items in tables.items():
        lines.append(f"[{table}]")
        lines += [f"{k} = {toml_value(v)}" for k, v in items.items()]
    # A short protocol, so that a valid config "starts" within a test's time.
    lines += ['[[phase]]', 'name = "check"', 'trials = 1', 'food = "left"']
    return "\n".join(lines) + "\n"


def _starts(cfg) -> None:
    """A valid config starts: its maze compiles in MuJoCo and the model runs one trial."""
    import mujoco

    from tamwg_mj.runner.experiment import build_agent
    from tamwg_mj.runner.trial import run_trial
    from tamwg_mj.sim.mjcf_builder import build_xml
    from tamwg_mj.worlds.kinematic import KinematicWorld

    mujoco.MjModel.from_xml_string(build_xml(cfg.maze, cfg.robot))
    agent = build_agent(cfg)
    world = KinematicWorld(cfg.maze, cfg.robot.reach_radius)
    short = dataclasses.replace(cfg.trial, max_decisions=3)   # a start, not a whole trial
    run_trial(world, agent, cfg.maze, PhaseConfig("check", 1, "left"), short,
              phase_trial=1, trial=1, start=cfg.maze.start_place or "base")


# Derandomized: CI sees the same examples every run (a failure is reproducible, not flaky).
@settings(max_examples=120, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(edits=st.dictionaries(st.sampled_from(KEYS), VALUES, min_size=1, max_size=3))
def test_every_config_is_refused_in_one_line_or_starts(tmp_path, capsys, edits):
    path = tmp_path / "c.toml"
    path.write_text(_toml_with(edits))
    try:
        cfg = load_run_config(path)
    except UserError:
        capsys.readouterr()
        code = main(["config", "--config", str(path)])
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 2
        assert len(err) == 1 and err[0].startswith("tamwg: error:") and "Traceback" not in err[0]
        return
    again = tmp_path / "again.toml"          # written back as TOML that reads as itself
    again.write_text(to_toml(cfg))
    assert load_run_config(again) == cfg
    _starts(cfg)


@pytest.mark.parametrize("text,needle", [
    ("[maze]\narm_length = 0.1\n", "arm_length"),
    ("[maze]\ncorridor_width = 0.2\n", "narrower than the robot"),
    ("[[maze.posts]]\nx = 0.0\ny = 1.0\ncolour = 'red'\n[[maze.posts]]\nx = 3.0\ny = 3.0\n"
     "colour = 'blue'\n[[maze.posts]]\nx = -3.0\ny = 3.0\ncolour = 'yellow'\n", "inside the maze"),
    ("[[maze.posts]]\nx = 2.0\ny = 3.0\ncolour = 'red'\n[[maze.posts]]\nx = 3.0\ny = 3.0\n"
     "colour = 'red'\n[[maze.posts]]\nx = -3.0\ny = 3.0\ncolour = 'yellow'\n", "already the colour"),
    ("[maze]\nbase_length = -2.0\n", "base_length"),
    ('[[phase]]\nname = "t"\ntrials = 0\n', "trials"),
    ("[model.wg]\nsimilarity = 'high'\n", "expected a number"),
    ("[modle]\n", "did you mean 'model'"),
    ("[model.schema]\ndrl_size = 10\n", "drl_size"),
    ("[model.fdl]\nneighbourhoods = 0\n", "neighbourhoods"),
    ("[model.schema]\nlandmark_max_distance = 0.0\n", "landmark_max_distance"),
    ("seed = [\n", "not valid TOML"),
])
def test_named_bad_inputs_exit_2_with_one_line(tmp_path, capsys, text, needle):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    assert main(["run", "--config", str(path), "--out", str(tmp_path / "o"), "--world",
                 "kinematic"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0], err


def test_unwritable_output_folder(tmp_path, capsys):
    import os

    if os.geteuid() == 0:
        # Root writes through permission bits: a folder below a plain file is unwritable.
        blocker = tmp_path / "file"
        blocker.write_text("")
        out = blocker / "sub"
    else:
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o500)
        out = ro / "sub"
    code = main(["run", "--world", "kinematic", "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "--out" in err[0]


def test_default_config_dumps_to_loadable_toml(tmp_path):
    path = tmp_path / "d.toml"
    path.write_text(to_toml(DEFAULT))
    assert load_run_config(path) == DEFAULT


@settings(max_examples=150, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(name=st.text(max_size=80), post=st.text(max_size=80))
def test_any_name_is_refused_in_one_line_or_written_back_as_itself(tmp_path, capsys, name, post):
    """Phase and post names: a name the loader takes goes into config.toml as TOML that
    reads back as the same name (so --resume works); any other gives one line."""
    path = tmp_path / "n.toml"
    path.write_text(f"[[phase]]\nname = {toml_value(name)}\n"
                    f"[[maze.posts]]\nname = {toml_value(post)}\nx = 1.9\ny = 3.4\n",
                    encoding="utf-8")
    try:
        cfg = load_run_config(path)
    except UserError:
        capsys.readouterr()
        assert main(["config", "--config", str(path)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("tamwg: error:")
        return
    again = tmp_path / "again.toml"
    again.write_text(to_toml(cfg), encoding="utf-8")
    back = load_run_config(again)
    assert back.phase[0].name == name and back.maze.posts[0].name == post
