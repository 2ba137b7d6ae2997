"""Reproducible, resumable runs: same seed -> same outputs; kill -9 and --resume -> no trial
lost or duplicated; existing run folders are not overwritten."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tamwg_mj.cli import main
from tamwg_mj.config.run import load_run_config
from tamwg_mj.runner.checkpoint import FORMAT_VERSION, run_identity
from tamwg_mj.runner.experiment import run_experiment

VOLATILE = {"wall_time_s", "sim_per_wall"}


def _strip(obj):
    if isinstance(obj, dict):
        return {k: _strip(v) for k, v in obj.items() if k not in VOLATILE and k != "versions"}
    if isinstance(obj, list):
        return [_strip(v) for v in obj]
    return obj


def _trials(folder: Path) -> list[dict]:
    return [_strip(json.loads(line)) for line in (folder / "trials.jsonl").read_text().splitlines()]


def _short_config(tmp_path: Path, world: str = "kinematic") -> Path:
    p = tmp_path / "short.toml"
    p.write_text(f'world = "{world}"\nseed = 4\n'
                 '[[phase]]\nname = "habituation"\ntrials = 4\nfood = "none"\nuntil_both_arms = true\n'
                 '[[phase]]\nname = "training"\ntrials = 4\nfood = "left"\n'
                 '[[phase]]\nname = "testing"\ntrials = 4\nfood = "right"\n')
    return p


def test_same_seed_gives_identical_outputs(tmp_path):
    cfg = load_run_config(_short_config(tmp_path))
    a = run_experiment(cfg, tmp_path / "a")
    b = run_experiment(cfg, tmp_path / "b")
    assert (tmp_path / "a" / "trials.jsonl").read_text() != ""
    assert _trials(tmp_path / "a") == _trials(tmp_path / "b")
    assert _strip(a) == _strip(b)


@pytest.mark.render
def test_same_seed_identical_on_the_physics_robot(tmp_path):
    cfg = load_run_config(_short_config(tmp_path, "physics"))
    run_experiment(cfg, tmp_path / "a")
    run_experiment(cfg, tmp_path / "b")
    assert _trials(tmp_path / "a") == _trials(tmp_path / "b")


def test_kill_9_then_resume_equals_uninterrupted_run(tmp_path):
    ref = tmp_path / "ref"
    assert main(["run", "--world", "kinematic", "--seed", "6", "--out", str(ref), "--quiet"]) == 0
    run = tmp_path / "killed"
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    proc = subprocess.Popen([sys.executable, "-m", "tamwg_mj.cli", "run", "--world", "kinematic",
                             "--seed", "6", "--out", str(run), "--quiet"], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    trials = run / "trials.jsonl"
    deadline = time.time() + 120
    while time.time() < deadline:
        if trials.exists() and len(trials.read_text().splitlines()) >= 12:
            break
        time.sleep(0.01)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    done = len(trials.read_text().splitlines())
    assert 12 <= done < len((ref / "trials.jsonl").read_text().splitlines())
    assert not (run / "summary.json").exists()
    assert main(["run", "--resume", str(run), "--quiet"]) == 0
    assert _trials(run) == _trials(ref)
    assert _strip(json.loads((run / "summary.json").read_text())["phases"]) == \
        _strip(json.loads((ref / "summary.json").read_text())["phases"])


def test_resume_after_a_cut_off_trial_line(tmp_path):
    """Killed between writing a trial's line and its checkpoint: the line is redone."""
    cfg_path = _short_config(tmp_path)
    ref = tmp_path / "ref"
    assert main(["run", "--config", str(cfg_path), "--out", str(ref), "--quiet"]) == 0
    run = tmp_path / "run"
    assert main(["run", "--config", str(cfg_path), "--out", str(run), "--quiet"]) == 0
    # Roll the checkpoint back by re-running the first half and appending a stale line.
    lines = (run / "trials.jsonl").read_text().splitlines()
    half = tmp_path / "half.toml"
    half.write_text(cfg_path.read_text().replace('name = "testing"\ntrials = 4',
                                                 'name = "testing"\ntrials = 1'))
    part = tmp_path / "part"
    assert main(["run", "--config", str(half), "--out", str(part), "--quiet"]) == 0
    # part's checkpoint is after trial N; give it the full config and one extra stale line.
    (part / "config.toml").write_text((run / "config.toml").read_text())
    n = len((part / "trials.jsonl").read_text().splitlines())
    ckpt = json.loads((part / "checkpoint.json").read_text())
    runner = part / ckpt["folder"] / "runner.json"
    state = json.loads(runner.read_text())
    state["state"]["finished"] = False
    state["state"]["phase_index"], state["state"]["phase_trial"] = 2, 1
    state["state"]["run_id"] = run_identity((run / "config.toml").read_text())
    runner.write_text(json.dumps(state))
    with (part / "trials.jsonl").open("a") as fh:
        fh.write(lines[n] + "\n")
    assert main(["run", "--resume", str(part), "--quiet"]) == 0
    assert _trials(part) == _trials(ref)


def test_existing_run_folder_needs_force(tmp_path, capsys):
    out = tmp_path / "r"
    cfg = _short_config(tmp_path)
    assert main(["run", "--config", str(cfg), "--out", str(out), "--quiet"]) == 0
    capsys.readouterr()
    assert main(["run", "--config", str(cfg), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--force" in err[0]
    assert main(["run", "--config", str(cfg), "--out", str(out), "--quiet", "--force"]) == 0


@pytest.mark.parametrize("setup,needle", [
    (lambda d: None, "not a run folder"),
    (lambda d: (d / "config.toml").write_text('world = "kinematic\n'), "not valid TOML"),
])
def test_resume_errors_are_one_line(tmp_path, capsys, setup, needle):
    d = tmp_path / "x"
    d.mkdir()
    setup(d)
    assert main(["run", "--resume", str(d)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0]


def test_checkpoint_from_another_format_version(tmp_path, capsys):
    out = tmp_path / "r"
    assert main(["run", "--config", str(_short_config(tmp_path)), "--out", str(out),
                 "--quiet"]) == 0
    pointer = json.loads((out / "checkpoint.json").read_text())
    pointer["format_version"] = 0
    (out / "checkpoint.json").write_text(json.dumps(pointer))
    capsys.readouterr()
    assert main(["run", "--resume", str(out)]) == 2
    assert "format version 0" in capsys.readouterr().err


class _Crash(Exception):
    pass


@pytest.mark.render
def test_physics_run_interrupted_then_resumed_equals_uninterrupted(tmp_path):
    """The physics world reseeds its sensor noise per (seed, trial): a resumed run draws the
    same noise as an uninterrupted one (at the high fault level, where the rat looks again and
    the walls correct the slipping heading: that state lives within a trial)."""
    cfg_path = tmp_path / "c.toml"
    cfg_path.write_text(_short_config(tmp_path, "physics").read_text() +
                        "[faults]\nrange_noise_sigma = 0.05\nrange_dropout_prob = 0.15\n"
                        "camera_noise_sigma = 20.0\nblack_frame_prob = 0.15\nwheel_slip = 0.08\n")
    cfg = load_run_config(cfg_path)
    run_experiment(cfg, tmp_path / "ref")

    def crash_after_three(rec):
        if rec.trial == 3:
            raise _Crash
    with pytest.raises(_Crash):
        run_experiment(cfg, tmp_path / "run", on_trial=crash_after_three)
    assert len((tmp_path / "run" / "trials.jsonl").read_text().splitlines()) == 3
    run_experiment(cfg, tmp_path / "run", resume=True)
    assert _trials(tmp_path / "run") == _trials(tmp_path / "ref")


@pytest.mark.parametrize("damage,needle", [
    (lambda d: (d / _ckpt(d) / "model.npz").write_bytes(b"PK\x03\x04 truncated"), "unreadable"),
    (lambda d: (d / "checkpoint.json").write_text(f'{{"format_version": {FORMAT_VERSION}}}'),
     "not a checkpoint folder"),
    (lambda d: (d / "config.toml").write_text((d / "config.toml").read_text().replace(
        "similarity = 0.8", "similarity = 0.75")), "belongs to another run"),
])
def test_damaged_run_folders_give_one_line(tmp_path, capsys, damage, needle):
    out = tmp_path / "r"
    assert main(["run", "--config", str(_short_config(tmp_path)), "--out", str(out),
                 "--quiet"]) == 0
    damage(out)
    capsys.readouterr()
    assert main(["run", "--resume", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0], err


def _ckpt(d: Path) -> str:
    return json.loads((d / "checkpoint.json").read_text())["folder"]


def test_resume_of_a_finished_run_says_so_and_keeps_whole_run_wall_time(tmp_path, capsys):
    out = tmp_path / "r"
    assert main(["run", "--config", str(_short_config(tmp_path)), "--out", str(out),
                 "--quiet"]) == 0
    first = json.loads((out / "summary.json").read_text())
    capsys.readouterr()
    assert main(["run", "--resume", str(out), "--quiet"]) == 0
    assert "already complete" in capsys.readouterr().err
    again = json.loads((out / "summary.json").read_text())
    # Bookkeeping, not speed: the resumed summary's total still counts the earlier trials.
    earlier = sum(json.loads(line)["wall_time_s"]
                  for line in (out / "trials.jsonl").read_text().splitlines())
    uncounted = earlier - again["totals"]["wall_time_s"]
    assert uncounted <= 0
    assert again["phases"] == first["phases"]
