"""kill -9 at random moments, 20 times, including before the first checkpoint: the run,
resumed after every kill, ends with the trials of an uninterrupted run (issue 15)."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from tamwg_mj.cli import main
from run_lines import trial_lines

KILLS = 20
# ~170 kinematic trials: long enough that all 20 kills land inside the run.
PROTOCOL = ('world = "kinematic"\nseed = 11\n'
            '[[phase]]\nname = "habituation"\ntrials = 8\nuntil_all_arms = true\n'
            '[[phase]]\nname = "training"\ntrials = 60\nfood = "left"\n'
            '[[phase]]\nname = "testing"\ntrials = 100\nfood = "right"\n')
CMD = [sys.executable, "-m", "tamwg_mj.cli", "run", "--quiet"]


def _count(path: Path) -> int:
    try:
        return len(path.read_text().splitlines())
    except (OSError, UnicodeDecodeError):
        return 0


def _start(out: Path, config: Path) -> subprocess.Popen:
    resume = (out / "config.toml").is_file()
    cmd = [*CMD, "--resume", str(out)] if resume else [*CMD, "--config", str(config), "--out",
                                                       str(out)]
    return subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            env=dict(os.environ, OPENBLAS_NUM_THREADS="1"))


def _kill_when(proc: subprocess.Popen, ready, timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s
    while proc.poll() is None and time.monotonic() < deadline and not ready():
        time.sleep(0.002)
    if proc.poll() is None:
        os.kill(proc.pid, signal.SIGKILL)
    proc.wait()


def test_twenty_kills_then_resume_equal_an_uninterrupted_run(tmp_path):
    config = tmp_path / "long.toml"
    config.write_text(PROTOCOL)
    ref = tmp_path / "ref"
    assert main(["run", "--quiet", "--config", str(config), "--out", str(ref)]) == 0
    total = _count(ref / "trials.jsonl")
    out = tmp_path / "killed"
    rng = np.random.default_rng(15)
    moments = []
    for k in range(KILLS):
        trials = out / "trials.jsonl"
        now = _count(trials)
        proc = _start(out, config)
        mode = ("config", "next_line", "lines", "delay")[k % 4] if k else "before_checkpoint"
        if mode == "before_checkpoint":         # the first trial's line is out, no checkpoint
            _kill_when(proc, lambda: _count(trials) >= 1 or (out / "checkpoint.json").exists())
        elif mode == "config":                  # as soon as the run folder holds a config
            _kill_when(proc, lambda: (out / "config.toml").exists())
        elif mode == "next_line":               # between a trial's line and its checkpoint
            _kill_when(proc, lambda: _count(trials) > now)
        elif mode == "lines":
            n = now + int(rng.integers(1, 10))
            _kill_when(proc, lambda: _count(trials) >= n)
        else:
            delay = float(rng.uniform(0.0, 2.0))
            t0 = time.monotonic()
            _kill_when(proc, lambda: time.monotonic() - t0 >= delay)
        moments.append((mode, _count(trials)))
        assert proc.returncode in (0, -signal.SIGKILL), proc.stderr.read()
    while True:                                  # finish the run
        proc = _start(out, config)
        assert proc.wait(timeout=120) == 0, proc.stderr.read()
        if (out / "summary.json").exists():
            break
    assert trial_lines(out) == trial_lines(ref), moments
    assert sorted(n for n in os.listdir(out) if n.startswith("ckpt-")) == [f"ckpt-{total:04d}"]
    assert not [n for n in os.listdir(out) if n.endswith(".tmp")]
