"""The runner: trials end on food, arm end or timeout; a stuck robot never hangs a run."""

import dataclasses
import json

from tamwg_mj.config.run import PhaseConfig, load_run_config
from tamwg_mj.runner.experiment import run_experiment
from tamwg_mj.runner.summary import trials_to_criterion
from tamwg_mj.worlds.base import ActResult
from tamwg_mj.worlds.kinematic import KinematicWorld


class StuckWorld(KinematicWorld):
    """A robot whose wheels spin without moving it: every move is blocked."""

    def act(self, decision):
        self.sim_time += 2.0
        return ActResult("blocked", 0.0, 2.0)


def test_stuck_robot_times_out_and_the_run_goes_on(tmp_path):
    cfg = load_run_config(None, {"world": "kinematic"})
    cfg = dataclasses.replace(cfg, phase=(PhaseConfig("habituation", 2, "none"),
                                          PhaseConfig("training", 1, "left")),
                              trial=dataclasses.replace(cfg.trial, max_decisions=6))
    world = StuckWorld(cfg.maze, cfg.robot.reach_radius)
    summary = run_experiment(cfg, tmp_path, world=world)
    recs = [json.loads(line) for line in (tmp_path / "trials.jsonl").read_text().splitlines()]
    assert [r["outcome"] for r in recs] == ["timeout"] * 3
    assert all(r["decisions"] == 6 and r["blocked_moves"] == 5 for r in recs)
    assert summary["totals"]["timeouts"] == 3


def test_sim_time_limit_ends_a_trial(tmp_path):
    cfg = load_run_config(None, {"world": "kinematic"})
    cfg = dataclasses.replace(cfg, phase=(PhaseConfig("p", 1, "none"),),
                              trial=dataclasses.replace(cfg.trial, max_trial_sim_s=5.0))
    world = StuckWorld(cfg.maze, cfg.robot.reach_radius)
    run_experiment(cfg, tmp_path, world=world)
    rec = json.loads((tmp_path / "trials.jsonl").read_text())
    assert rec["outcome"] == "timeout" and rec["decisions"] == 4


def test_outcomes_and_choices_in_the_kinematic_maze(tmp_path):
    cfg = load_run_config(None, {"world": "kinematic", "seed": 2})
    cfg = dataclasses.replace(cfg, phase=(PhaseConfig("habituation", 8, "none", until_all_arms=True),
                                          PhaseConfig("training", 4, "left")))
    summary = run_experiment(cfg, tmp_path)
    recs = [json.loads(line) for line in (tmp_path / "trials.jsonl").read_text().splitlines()]
    hab = [r for r in recs if r["phase"] == "habituation"]
    assert {r["choice"] for r in hab} == {"left", "right"} and len(hab) < 8
    assert all(r["outcome"] == "arm_end" and not r["rewarded"] for r in hab)
    train = [r for r in recs if r["phase"] == "training"]
    assert all((r["outcome"] == "food") == r["rewarded"] == (r["choice"] == "left")
               for r in train) and any(r["rewarded"] for r in train)
    assert summary["phases"]["habituation"]["correct_rate"] is None
    assert summary["phases"]["training"]["wg_nodes_end"] == recs[-1]["wg_nodes"]
    assert set(summary["versions"]) >= {"numpy", "mujoco", "rerun-sdk"}


def test_trials_to_criterion():
    assert trials_to_criterion([True] * 5) == 1
    assert trials_to_criterion([False, False, True, True, True, True, True, False]) == 3
    assert trials_to_criterion([True, True, True, True, False]) is None


def test_trial_lines_reach_the_disk_before_each_checkpoint_not_after_every_trial(
        tmp_path, monkeypatch):
    """kill -9 needs only the flush; a power loss needs the lines a checkpoint counts on disk
    before the checkpoint: one fsync of trials.jsonl before each checkpoint, none per trial."""
    import os

    import tamwg_mj.runner.experiment as experiment

    events: list[str] = []
    real_fsync, real_write = os.fsync, experiment.write_checkpoint
    lines = tmp_path / "trials.jsonl"

    def fsync(fd):
        if os.path.realpath(f"/proc/self/fd/{fd}") == str(lines.resolve()):
            events.append(f"fsync lines={len(lines.read_text().splitlines())}")
        return real_fsync(fd)

    def write(run_dir, agent, state):
        events.append(f"checkpoint trials={state.trials_done}")
        return real_write(run_dir, agent, state)

    monkeypatch.setattr(experiment.os, "fsync", fsync)
    monkeypatch.setattr(experiment, "write_checkpoint", write)
    cfg = load_run_config(None, {"world": "kinematic", "checkpoint_every_s": 3600.0})
    cfg = dataclasses.replace(cfg, phase=(PhaseConfig("habituation", 3, "none"),
                                          PhaseConfig("training", 3, "left")))
    run_experiment(cfg, tmp_path)
    # Two phase ends, two checkpoints: each right after the lines it counts were synced.
    assert events == ["fsync lines=3", "checkpoint trials=3",
                      "fsync lines=6", "checkpoint trials=6"]


def test_checkpoints_fall_due_on_the_clock_given(tmp_path, monkeypatch):
    """``tamwg bench`` hands the runner a clock without its floor's slices: on a clock that
    stands still only the phases' ends are due; on the wall clock every trial is."""
    import tamwg_mj.runner.experiment as experiment

    done: list[int] = []
    real_write = experiment.write_checkpoint

    def write(run_dir, agent, state):
        done.append(state.trials_done)
        return real_write(run_dir, agent, state)

    monkeypatch.setattr(experiment, "write_checkpoint", write)
    cfg = load_run_config(None, {"world": "kinematic", "checkpoint_every_s": 1e-9})
    cfg = dataclasses.replace(cfg, phase=(PhaseConfig("habituation", 3, "none"),
                                          PhaseConfig("training", 3, "left")))
    run_experiment(cfg, tmp_path / "still", clock=lambda: 100.0)
    assert done == [3, 6]
    done.clear()
    run_experiment(cfg, tmp_path / "wall")
    assert done == [1, 2, 3, 4, 5, 6]
