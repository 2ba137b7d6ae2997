"""README and configs/default.toml stay in step with the code."""

from pathlib import Path

from tamwg_mj.config.dump import iter_keys, markdown_table, to_toml
from tamwg_mj.config.run import load_run_config
from tamwg_mj.commands.config import HEADER

ROOT = Path(__file__).resolve().parent.parent


def test_readme_lists_every_config_key():
    readme = (ROOT / "README.md").read_text()
    missing = [key for key, _, _ in iter_keys(load_run_config()) if f"`{key}`" not in readme]
    assert not missing, f"README.md lacks keys (run `tamwg config --markdown`): {missing}"


def test_readme_key_table_gives_the_code_defaults():
    """The README's table is what `tamwg config --markdown` prints: a default changed in the
    code (a rate, a threshold) shows here as a stale row."""
    readme = (ROOT / "README.md").read_text()
    stale = [row for row in markdown_table(load_run_config()).splitlines() if row not in readme]
    assert not stale, f"README.md's key table is stale (run `tamwg config --markdown`): {stale}"


def test_default_toml_is_the_defaults():
    text = (ROOT / "configs" / "default.toml").read_text()
    assert text == to_toml(load_run_config(), HEADER), "regenerate: tamwg config > configs/default.toml"
    assert load_run_config(ROOT / "configs" / "default.toml") == load_run_config()


def test_readme_gives_the_two_setup_commands_and_ci_runs_the_test_one():
    readme = (ROOT / "README.md").read_text()
    assert "make run" in readme and "make test" in readme
    assert "make test" in (ROOT / ".ci" / "run").read_text()


def test_readme_results_table_has_the_rows_tamwg_prints():
    from tamwg_mj.sweep.table import ROWS

    readme = (ROOT / "README.md").read_text()
    missing = [f"{label} (`{key}`)" for key, label in ROWS if f"| {label} (`{key}`)" not in readme]
    assert not missing, f"README.md's results table lacks rows: {missing}"


def test_readme_lists_every_command():
    from tamwg_mj.cli import COMMANDS

    readme = (ROOT / "README.md").read_text()
    names = [m.rsplit(".", 1)[-1].replace("_", "-") for m in COMMANDS]
    assert not [n for n in names if f"| `tamwg {n}" not in readme]


def test_readme_figures_exist_as_png_and_pdf():
    import re

    from tamwg_mj.files import is_ours

    readme = (ROOT / "README.md").read_text()
    shown = re.findall(r"\]\((docs/figures/(?:physics|kinematic|compare|okeefe)/[^)]+\.png)\)",
                       readme)
    assert len(shown) >= 6
    for png in shown:
        pdf = (ROOT / png).with_suffix(".pdf")
        assert is_ours(ROOT / png, "png") and is_ours(pdf, "pdf"), png
        assert pdf.stat().st_size < 200_000, f"{pdf} is large: a rasterised image inside?"
