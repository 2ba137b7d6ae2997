"""Seeds forked from the warm server (sweep/forked.py) run as fresh interpreters run them:
the same trials, their output in the seed's log, the worker's exit code; and the server
forks them from a process of one thread (a fork of a process with more deadlocks where the
child needs what the missing thread held)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from tamwg_mj.cli import main as cli_main
from tamwg_mj.sweep import forked, scheduler
from protocols import short_protocol

SHORT = short_protocol(training=3)


def _trials(folder) -> list[dict]:
    return [{k: v for k, v in json.loads(line).items() if k != "wall_time_s"}
            for line in (folder / "trials.jsonl").read_text().splitlines()]


def test_a_forked_seed_runs_the_fresh_interpreters_trials(tmp_path, write_toml, monkeypatch):
    assert forked.available()          # Linux CI: the forkserver is what sweeps use
    cfg = write_toml(SHORT, "short.toml")
    args = ["sweep", "--seeds", "0-1", "--jobs", "2", "--world", "kinematic", "--config",
            str(cfg)]
    assert cli_main([*args, "--out", str(tmp_path / "forked")]) == 0
    monkeypatch.setattr(forked, "available", lambda: False)
    assert cli_main([*args, "--out", str(tmp_path / "fresh")]) == 0
    for seed in ("seed-000", "seed-001"):
        a, b = tmp_path / "forked" / seed, tmp_path / "fresh" / seed
        assert _trials(a) == _trials(b) and len(_trials(a)) >= 4
        assert (a / "graph_habituation.json").read_bytes() == \
            (b / "graph_habituation.json").read_bytes()


def test_a_forked_seeds_error_reaches_its_log_and_exit_code(tmp_path, write_toml):
    cfg = write_toml(SHORT, "short.toml")
    task = scheduler.Task(0, tmp_path, sets=("model.no_such_key=1",))
    handle = scheduler.LocalLauncher(cfg, "kinematic").start(task)
    assert handle.wait() == 2 and handle.poll() == 2
    log = (scheduler.seed_dir(tmp_path, 0) / scheduler.LOG_FILE).read_text()
    assert "tamwg: error:" in log and "no_such_key" in log


def test_a_fork_server_that_cannot_start_leaves_fresh_interpreters(tmp_path, write_toml,
                                                                   monkeypatch, capsys):
    def no_server():
        raise OSError("AF_UNIX path too long")
    monkeypatch.setattr(forked, "_context", no_server)
    monkeypatch.setattr(forked, "_broken", [])
    cfg = write_toml(SHORT, "short.toml")
    handle = scheduler.LocalLauncher(cfg, "kinematic").start(scheduler.Task(0, tmp_path))
    assert not isinstance(handle, forked.ForkedHandle)          # a subprocess.Popen
    assert handle.wait() == 0
    assert "fork server could not start (OSError: AF_UNIX path too long)" in \
        capsys.readouterr().err
    assert len(_trials(scheduler.seed_dir(tmp_path, 0))) >= 4


def test_the_warm_server_has_one_thread() -> None:
    # OpenCV's pool, started by a warm-up's OpenCV call, once hung every physics seed: its
    # cv2.setNumThreads(1) waited for a worker thread that the fork had not copied.
    # And the server has loaded perception's kernels, so its forks need not.
    # Its loaded objects are frozen out of the collector's scans (a seed's full collection
    # took 50 ms with them), and the config writer has read its comments.
    code = ("import gc, tamwg_mj.sweep.warm\n"
            "from perception import compiled\n"
            "print(next(l.split()[1] for l in open('/proc/self/status') "
            "if l.startswith('Threads:')), compiled._KERNELS is not None, "
            "gc.get_freeze_count() > 100_000, "
            "__import__('tamwg_mj.config.dump').config.dump._module_classes.cache_info()"
            ".currsize > 0)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300, check=True).stdout
    assert out.split() == ["1", "True", "True", "True"]


@pytest.mark.render
def test_a_forked_physics_seed_finishes(tmp_path, write_toml):
    cfg = write_toml(short_protocol(training=1), "short.toml")
    handle = scheduler.LocalLauncher(cfg, "physics").start(scheduler.Task(0, tmp_path))
    assert isinstance(handle, forked.ForkedHandle)
    handle.proc.join(timeout=240)
    if handle.poll() is None:
        handle.terminate()
        pytest.fail("the forked physics seed did not finish in 240 s (a deadlock?)")
    assert handle.poll() == 0
    assert len(_trials(scheduler.seed_dir(tmp_path, 0))) >= 3
