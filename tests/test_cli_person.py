"""The command line for a person: --version, a default run folder that never collides,
the figures a run ends with, and progress with the time left."""

from __future__ import annotations

import io
import json

import pytest

import tamwg_mj
from tamwg_mj.cli import main
from tamwg_mj.runner.progress import Counter, Line, bar, clock, eta, eta_text
from tamwg_mj.runner.runfolder import new_run_folder
from tamwg_mj.sweep.table import ROWS
from test_sweep import SHORT

TINY = 'world = "kinematic"\n' + SHORT


def test_version(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"tamwg {tamwg_mj.__version__}"


@pytest.mark.parametrize("seconds, text", [
    (0, "0:00"), (0.2, "0:01"), (59, "0:59"), (61, "1:01"), (600, "10:00"),
    (3723, "1:02:03"),
])
def test_clock(seconds, text):
    assert clock(seconds) == text


def test_eta_is_the_pace_so_far():
    assert eta(0, 10, 5.0) is None                    # nothing done: no estimate
    assert eta(4, 6, 8.0) == pytest.approx(12.0)      # 2 s an item, 6 to go
    assert eta(10, 0, 8.0) == 0.0
    assert eta_text(None) == "ETA --:--" and eta_text(75) == "ETA 1:15"
    assert bar(0.5, 10) == "[#####-----]" and bar(2.0, 4) == "[####]"


class _Clock:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


def test_counter_keeps_its_total_and_a_log_stays_readable():
    stream, now = io.StringIO(), _Clock()
    c = Counter(40, stream, "poses:", log_s=5.0, now=now)
    for k in range(1, 41):
        now.t += 0.5                                  # 0.5 s a pose, 20 s in all
        c.update(k)
    c.close()
    lines = stream.getvalue().splitlines()
    assert 4 <= len(lines) <= 6                       # one line per 5 s, and the last
    assert all("/40 " in line for line in lines)      # the total never moves
    assert lines[0].startswith("poses: [") and "ETA 0:" in lines[0]
    assert lines[-1].endswith("ETA 0:00") and " 40/40 " in lines[-1]


def test_a_terminal_line_is_redrawn_in_place():
    class Tty(io.StringIO):
        def isatty(self) -> bool:
            return True
    stream, now = Tty(), _Clock()
    line = Line(stream, now=now)
    line.show("a")
    line.show("b")                                    # too soon: skipped
    now.t += 1
    line.show("c")
    line.close()
    assert stream.getvalue() == "\r\x1b[Ka\r\x1b[Kc\n"


def test_new_run_folders_never_collide(tmp_path):
    a = new_run_folder(tmp_path / "runs", now=0.0)
    b = new_run_folder(tmp_path / "runs", now=0.0)    # the same second
    assert a != b and a.is_dir() and b.is_dir()
    assert a.name.startswith("run-") and b.name == a.name + "-2"


@pytest.mark.slow
def test_two_runs_without_out_go_to_two_new_folders(tmp_path, monkeypatch, capsys):
    (tmp_path / "tiny.toml").write_text(TINY)
    monkeypatch.chdir(tmp_path)
    for _ in range(2):
        assert main(["run", "--config", "tiny.toml"]) == 0
    runs = sorted((tmp_path / "runs").iterdir())
    assert len(runs) == 2 and all((r / "summary.json").is_file() for r in runs)
    captured = capsys.readouterr()
    err = captured.err
    for r in runs:
        assert f"the run goes to {r.relative_to(tmp_path)}" in err
    # It ends with the README's figures, row by row, and a stable total with ETA before.
    for _, label in ROWS:
        assert label in err
    assert "/<=8 " in err and "ETA " in err
    first = json.loads(captured.out[:captured.out.index("}\n{") + 1])
    assert first["world"] == "kinematic"


def test_run_set_sets_a_key_as_the_file_would_and_refuses_what_it_cannot(tmp_path, capsys):
    from tamwg_mj.cli import main

    out = tmp_path / "wg"
    assert main(["run", "--world", "kinematic", "--quiet", "--out", str(out),
                 "--set", "model.lesion=wg", "--set", "trial.max_decisions=40"]) == 0
    text = (out / "config.toml").read_text()
    assert 'lesion = "wg"' in text and "max_decisions = 40" in text
    capsys.readouterr()
    for args, says in (
            (["--set", "model.lesoin=wg"], "did you mean 'lesion'"),
            (["--set", "model.lesion=none,wg"], "one value for one run, got 2"),
            (["--set", "model.lesion=3"], "must be one of"),
            (["--set", "model"], "expected KEY=VALUE"),
            (["--set", "seed=3", "--seed", "4"], "both set it"),
            (["--set", "model.lesion=wg", "--set", "model.lesion=tam"], "given twice")):
        assert main(["run", "--world", "kinematic", "--quiet", "--out", str(tmp_path / "x"),
                     *args]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and says in err, err
    assert not (tmp_path / "x").exists()
    assert main(["run", "--resume", str(out), "--set", "model.lesion=tam"]) == 2
    assert "drop --config/--set" in capsys.readouterr().err
