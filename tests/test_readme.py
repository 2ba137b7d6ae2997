"""README and configs/default.toml stay in step with the code."""

from pathlib import Path

from tamwg_mj.config.dump import iter_keys, to_toml
from tamwg_mj.config.run import load_run_config
from tamwg_mj.commands.config import HEADER

ROOT = Path(__file__).resolve().parent.parent


def test_readme_lists_every_config_key():
    readme = (ROOT / "README.md").read_text()
    missing = [key for key, _, _ in iter_keys(load_run_config()) if f"`{key}`" not in readme]
    assert not missing, f"README.md lacks keys (run `tamwg config --markdown`): {missing}"


def test_default_toml_is_the_defaults():
    text = (ROOT / "configs" / "default.toml").read_text()
    assert text == to_toml(load_run_config(), HEADER), "regenerate: tamwg config > configs/default.toml"
    assert load_run_config(ROOT / "configs" / "default.toml") == load_run_config()


def test_readme_gives_the_two_setup_commands_and_ci_runs_the_test_one():
    readme = (ROOT / "README.md").read_text()
    assert "make run" in readme and "make test" in readme
    assert "make test" in (ROOT / ".ci" / "run").read_text()
