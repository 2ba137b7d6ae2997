"""The compiled turn and move loops (sim/drive_loops.py) against their reference, the Python
MotionExecutor over World.step: the same results, odometry, path and stops, decision by
decision, and the same trials in a physics run."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from controllers.executor import MotionExecutor
from tamwg_mj.config.robot import RobotConfig
from tamwg_mj.errors import TrialStopped
from tamwg_mj.sim.compiled_executor import CompiledExecutor
from tamwg_mj.sim.noise_stack import NOISE_BATCH
from tamwg_mj.sim.world import World

# Turns each way and across the wrap, a long drive up the base, a drive into the end wall
# (blocked by the range check), a reverse and a turn that cannot settle in its timeout.
DECISIONS = [(90.0, 0.0), (-170.0, 0.0), (90.0, 0.35), (90.0, 2.0), (-90.0, -0.1),
             (45.0, 0.05), (179.0, 0.0), (-179.5, 0.2)]


def _pair(robot: RobotConfig | None = None, seed: int = 4):
    worlds = (World(robot=robot), World(robot=robot))
    for w in worlds:
        w.reset(seed=seed)
        w.set_limits(max_steps=10**7)
    ref_path: list = []
    ref = MotionExecutor(worlds[0], wheel_base_m=worlds[0].robot.wheel_base,
                         on_control=lambda obs: ref_path.append(
                             (obs.sim_time_s, *worlds[0].true_pose)))
    new_path: list = []
    new = CompiledExecutor(worlds[1], wheel_base_m=worlds[1].robot.wheel_base,
                           on_path=lambda rows: new_path.extend(map(tuple, rows.tolist())))
    return worlds, (ref, new), (ref_path, new_path)


def _state(world: World) -> tuple:
    return (world.observe_motion().odom_pose, world.true_pose, world.steps_taken,
            world.data.time, world._enc_prev, world._gyro_last, _next_noise(world))


def _next_noise(world: World, k: int = 3000) -> list[float]:
    """The next ``k`` gyro samples World.step would pop (the compiled loops draw whole
    batches ahead of time: the same stream)."""
    import copy

    rng, left = copy.deepcopy(world.rng), world._noise.left()
    out = []
    while len(out) < k:
        if not left:
            left = rng.standard_normal(NOISE_BATCH).tolist()
        out.append(left.pop())
    return out


def test_every_decision_ends_as_the_reference_does():
    worlds, (ref, new), (ref_path, new_path) = _pair()
    try:
        statuses = set()
        for heading, move in DECISIONS:
            a = ref.execute(heading, move)
            b = new.execute(heading, move)
            assert a == b, (heading, move)
            assert _state(worlds[0]) == _state(worlds[1])
            statuses.add(a.status)
        assert ref_path == new_path and len(ref_path) > 500
        assert {"done", "blocked"} <= statuses
    finally:
        for w in worlds:
            w.close()


def test_timeouts_and_stalls_match():
    """A turn too slow for its timeout, and a creep too slow for the stall window."""
    worlds, (ref, new), _ = _pair()
    try:
        for ex in (ref, new):
            ex.config = dataclasses.replace(ex.config, turn_timeout_s=0.3, stall_min_turn_deg=80)
        a, b = ref.turn(170.0), new.turn(170.0)
        assert a == b and a.status in ("timeout", "blocked")
        for ex in (ref, new):
            ex.config = dataclasses.replace(ex.config, cruise_speed=0.02, min_speed=0.01,
                                            stall_min_progress_m=0.5)
        a, b = ref.move(0.3, 90.0), new.move(0.3, 90.0)
        assert a == b and a.status == "blocked" and "stalled" in a.reason
    finally:
        for w in worlds:
            w.close()


def test_the_step_limit_stops_both_at_the_same_period():
    worlds, (ref, new), _ = _pair()
    try:
        for w in worlds:
            w.set_limits(max_steps=400)
        for ex in (ref, new):
            with pytest.raises(TrialStopped) as exc:
                ex.execute(90.0, 1.0)
            assert exc.value.outcome == "step_limit"
        assert _state(worlds[0]) == _state(worlds[1])
    finally:
        for w in worlds:
            w.close()


def test_an_unstable_simulation_stops_the_compiled_loop():
    with World() as world:
        world.reset(seed=0)
        ex = CompiledExecutor(world, wheel_base_m=world.robot.wheel_base)
        ex.turn(90.0)
        world.data.qvel[:] = 1e30
        with pytest.raises(TrialStopped) as exc:
            ex.move(0.2, 90.0)
        assert exc.value.outcome == "unstable"


def test_noiseless_encoders_with_ticks_match():
    """Quantised encoders, no gyro noise and another seed: the other branches of a period."""
    robot = dataclasses.replace(RobotConfig(), gyro_noise_dps=0.0, encoder_ticks_per_rev=90)
    worlds, (ref, new), _ = _pair(robot, seed=11)
    try:
        for heading, move in DECISIONS[:4]:
            assert ref.execute(heading, move) == new.execute(heading, move)
            assert _state(worlds[0]) == _state(worlds[1])
    finally:
        for w in worlds:
            w.close()


@pytest.mark.slow
def test_a_physics_run_has_the_same_trials_with_either_backend(tmp_path):
    from tamwg_mj.config.run import load_run_config
    from tamwg_mj.runner.experiment import run_experiment
    from tests.run_lines import trial_lines

    base = load_run_config(None)
    short = tuple(dataclasses.replace(p, trials=min(p.trials, 3)) for p in base.phase)
    lines = {}
    for backend in ("numba", "python"):
        cfg = dataclasses.replace(base, control_backend=backend, phase=short, seed=2)
        run_experiment(cfg, tmp_path / backend)
        lines[backend] = trial_lines(tmp_path / backend)
    assert lines["numba"] == lines["python"] and len(lines["numba"]) >= 6
    assert not math.isnan(np.mean([t["sim_time_s"] for t in lines["numba"]]))


def test_the_wall_clock_limit_stops_a_motion_inside_the_loop():
    """A turn that never settles (a 600 s timeout): only the wall-clock deadline ends it,
    within the motion, as World.step's own check does."""
    import time

    with World() as world:
        world.reset(seed=0)
        ex = CompiledExecutor(world, wheel_base_m=world.robot.wheel_base)
        ex.config = dataclasses.replace(ex.config, heading_tol_deg=1e-9, rate_tol_dps=1e-9,
                                        turn_timeout_s=600.0)
        world.set_limits(deadline=time.perf_counter() + 0.2)
        with pytest.raises(TrialStopped) as exc:
            ex.turn(90.0)
        assert exc.value.outcome == "wall_limit"
        assert world.data.time < 600.0


def test_a_bad_control_backend_is_one_line_naming_the_key(write_toml, capsys, tmp_path):
    from tamwg_mj.cli import main

    path = write_toml('control_backend = "cuda"\n')
    assert main(["run", "--quiet", "--config", str(path), "--out", str(tmp_path / "o")]) == 2
    assert not (tmp_path / "o").exists()
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "control_backend" in err[0] and "python" in err[0], err


def test_compiled_loops_that_cannot_load_say_how_to_run_without_them(monkeypatch):
    from tamwg_mj.config.run import load_run_config
    from tamwg_mj.errors import UserError
    from tamwg_mj.sim import compiled_executor
    from tamwg_mj.worlds.physics import PhysicsWorld

    def missing() -> int:
        raise OSError("no clock_gettime")

    monkeypatch.setattr(compiled_executor, "clock_address", missing)
    with pytest.raises(UserError, match='control_backend = "python"'):
        PhysicsWorld(load_run_config(None))

    def no_cache() -> int:
        raise RuntimeError("cannot cache function '_wrap': no locator available")

    monkeypatch.setattr(compiled_executor, "clock_address", no_cache)
    with pytest.raises(UserError, match='NUMBA_CACHE_DIR.*control_backend = "python"'):
        PhysicsWorld(load_run_config(None))


def test_the_physics_world_runs_opencv_on_one_thread():
    """OpenCV's pool cost more system time than it saved on the small frames (README,
    "Speed"), and a sweep's other seed needs the second core."""
    import cv2

    from tamwg_mj.config.run import load_run_config
    from tamwg_mj.worlds.physics import PhysicsWorld

    cv2.setNumThreads(2)
    world = PhysicsWorld(load_run_config(None))
    try:
        assert cv2.getNumThreads() == 1
    finally:
        world.close()


def test_a_cone_changed_between_moves_is_the_one_read():
    """The cone's rays are cached per width: a config replaced between moves is read (a
    cone too narrow to hold a ray, then the default one, before the end wall)."""
    worlds, (ref, new), _ = _pair()
    try:
        for ex in (ref, new):
            ex.config = dataclasses.replace(ex.config, front_cone_deg=1e-6)
            ex.execute(90.0, 0.2)
            ex.config = dataclasses.replace(ex.config, front_cone_deg=10.0)
        a, b = ref.execute(90.0, 4.0), new.execute(90.0, 4.0)
        assert a == b and "wall closer" in a.reason
        assert _state(worlds[0]) == _state(worlds[1])
    finally:
        for w in worlds:
            w.close()


def test_the_fork_servers_warm_up_runs_the_compiled_loops():
    """sweep/warm.py swallows its errors (a seed reports them): call what it calls."""
    from tamwg_mj.sim.compiled_executor import warm_up

    warm_up()
