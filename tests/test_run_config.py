"""Run configs: defaults, overrides and one-line errors."""

import pytest

from tamwg_mj.config.run import load_run_config
from tamwg_mj.errors import ConfigError, UserError


def _write(tmp_path, text):
    p = tmp_path / "c.toml"
    p.write_text(text)
    return p


def test_defaults_follow_the_paper():
    cfg = load_run_config()
    assert [(p.name, p.trials, p.food) for p in cfg.phase] == [
        ("habituation", 8, "none"), ("training", 15, "left"), ("testing", 40, "right")]
    # The paper's testing phase took the rat about 20 trials to reverse: 40 leave room for
    # its slowest seeds and for trials 31-40 to be scored.
    assert cfg.phase[0].until_all_arms and cfg.world == "physics"


def test_overrides_and_tables(tmp_path):
    p = _write(tmp_path, 'seed = 4\n[maze]\narm_length = 1.2\n[model.wg]\nsimilarity = 0.7\n'
               '[[phase]]\nname = "t"\ntrials = 2\nfood = "left"\n')
    cfg = load_run_config(p, {"seed": 9, "world": "kinematic"})
    assert (cfg.seed, cfg.world, cfg.maze.arm_length, cfg.model.wg.similarity) == \
        (9, "kinematic", 1.2, 0.7)
    assert len(cfg.phase) == 1


@pytest.mark.parametrize("text,needle", [
    ("sed = 1\n", "did you mean 'seed'"),
    ("[maze]\narm_lenght = 1.0\n", "maze.arm_lenght"),
    ("[maze]\narm_length = 'long'\n", "expected a number"),
    ("[maze]\narm_length = -1.0\n", "arm_length"),
    ('[[phase]]\nname = "x"\ntrials = 0\n', "trials"),
    ('[[phase]]\nname = "x"\nfood = "middle"\n', "unknown place 'middle'"),
    ('world = "mars"\n', "world"),
])
def test_bad_configs_name_the_key(tmp_path, text, needle):
    with pytest.raises(ConfigError, match=needle):
        load_run_config(_write(tmp_path, text))


def test_malformed_and_missing_files(tmp_path):
    with pytest.raises(UserError, match="not valid TOML"):
        load_run_config(_write(tmp_path, "seed = = 1\n"))
    with pytest.raises(UserError, match="not found"):
        load_run_config(tmp_path / "nope.toml")
