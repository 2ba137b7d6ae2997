"""Every bad input one line and exit 2, or a run that completes (issue 15): non-finite and
insane config values, names, bad files, flags, and the limits that keep a trial from hanging."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tamwg_mj.cli import main
from tamwg_mj.config.dump import iter_keys
from tamwg_mj.config.run import load_run_config

DEFAULT = load_run_config()
FLOAT_KEYS = [k for k, v, _ in iter_keys(DEFAULT) if isinstance(v, float) and "[]" not in k]
SHORT = '[[phase]]\nname = "habituation"\ntrials = 1\n'


def _toml(key: str, value: str) -> str:
    table, _, name = key.rpartition(".")
    head = f"[{table}]\n" if table else ""
    return f"{head}{name} = {value}\n"


def _refused(capsys, args: list[str], needle: str = "") -> str:
    capsys.readouterr()
    code = main(args)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    assert "error:" in err[0] and needle in err[0], err
    return err[0]


@pytest.mark.parametrize("value", ["inf", "-inf", "nan"])
def test_non_finite_numbers_are_refused_for_every_float_key(tmp_path, capsys, value):
    for key in FLOAT_KEYS:
        path = tmp_path / "c.toml"
        path.write_text(_toml(key, value))
        line = _refused(capsys, ["config", "--config", str(path)], "finite")
        assert key.rpartition(".")[2] in line


@pytest.mark.parametrize("text,needle", [
    ("[robot]\nbody_mass = 1e300\n", "body_mass"),
    ("[robot]\nbody_mass = 1e-9\n", "body_mass"),
    ("[robot]\nwheel_radius = 1e-6\n", "wheel_radius"),
    ("[robot]\ntimestep = 0.5\n", "timestep"),
    ("[robot]\ncamera_width = 100000\n", "camera_width"),
    ("[robot]\nrange_rays = 1000000\n", "range_rays"),
    ("[controller]\nturn_timeout_s = 1e9\n", "turn_timeout_s"),
    ("[faults]\nwheel_slip = 1e9\n", "wheel_slip"),
    ("[maze]\nbase_length = 1e6\n", "base_length"),
    ("[[maze.posts]]\nname = 'p'\nx = 3.0\ny = 3.0\nheight = 1e9\n", "height"),
    ("[model.fdl]\nunits = 10000000\n", "model.fdl.units"),
    ("[model.schema]\ndrl_size = 100000\n", "drl_size"),
    ("[model.schema]\ndrl_size = 600\n", "GiB"),
    ("seed = 99999999999999999999999\n", "64-bit"),
    ("[trial]\nmax_decisions = 100000000\n", "max_decisions"),
    ("[model.fdl]\nlearning_rate = 1e300\n", "learning_rate"),
    ("[model.tam]\ncritic_rate = 1e300\n", "critic_rate"),
    ("[model.schema]\ndrl_sigma = 1e-300\n", "drl_sigma"),
    ("[model.schema]\nipcl_gains = [1e308, 1.0, 1.0]\n", "ipcl_gains"),
    ("[model.wg]\npath_depth = 1000000\n", "path_depth"),
    ("[model.action]\nnoise_tam = 1e300\n", "noise_tam"),
    ("[model.tam]\ncritic_rate = " + "9" * 5000 + "\n", "not a usable TOML"),
    ("seed = " + "9" * 5000 + "\n", "not a usable TOML"),
    ('[[phase]]\nname = "a\\nb"\n', "control character"),
    ('[[phase]]\nname = "tab\\there"\n', "control character"),
    ('[[phase]]\nname = " padded"\n', "leading or trailing"),
    (f'[[phase]]\nname = "{"x" * 65}"\n', "at most 64"),
    ('[[maze.posts]]\nname = "bad\\u0007"\nx = 3.0\ny = 3.0\n', "control character"),
    ("[[maze.posts]]\nname = 'a'\nx = 3.0\ny = 3.0\n[[maze.posts]]\nname = 'a'\nx = -3.0\n"
     "y = 3.0\ncolour = 'blue'\n", "names two posts"),
])
def test_insane_values_and_bad_names_are_refused(tmp_path, capsys, text, needle):
    path = tmp_path / "c.toml"
    path.write_text(text)
    _refused(capsys, ["run", "--config", str(path), "--out", str(tmp_path / "o")], needle)
    assert not (tmp_path / "o").exists() or os.listdir(tmp_path / "o") == [".lock"]


@pytest.mark.parametrize("name", ["floor", "wall_0", "food", "chassis", "a/b", "größe: 1 m"])
def test_any_printable_post_or_phase_name_runs_and_resumes(tmp_path, name):
    """Post names are labels (the MJCF names posts by colour), so MJCF's reserved names and
    separators are fine; every name is written back as TOML the run can resume from."""
    path = tmp_path / "c.toml"
    path.write_text('world = "physics"\n[perception]\ncameras = false\n'
                    f'[[maze.posts]]\nname = {json.dumps(name)}\nx = 1.9\ny = 3.4\n'
                    f'[[phase]]\nname = {json.dumps(name)}\ntrials = 1\n'
                    '[trial]\nmax_decisions = 2\n')
    out = tmp_path / "o"
    assert main(["run", "--quiet", "--config", str(path), "--out", str(out)]) == 0
    assert load_run_config(out / "config.toml").phase[0].name == name
    assert main(["run", "--quiet", "--resume", str(out)]) == 0


def _not_utf8(p: Path) -> None:
    p.write_bytes(b'seed = 1\n# caf\xe9\n')


@pytest.mark.parametrize("make,needle", [
    (lambda p: p.write_bytes(os.urandom(2000) + b"\xff"), "not UTF-8"),
    (_not_utf8, "not UTF-8"),
    (lambda p: p.write_bytes(b"seed = 1\x00\n"), "not valid TOML"),
    (lambda p: p.mkdir(), "is a folder"),
    (lambda p: None, "not found"),
])
def test_bad_config_files_give_one_line(tmp_path, capsys, make, needle):
    path = tmp_path / "c.toml"
    make(path)
    for cmd in (["config"], ["run", "--out", str(tmp_path / "o")], ["build-assets", "--out",
                str(tmp_path / "x.xml")], ["drive", "--route", "left", "--out",
                                           str(tmp_path / "d")]):
        _refused(capsys, [*cmd, "--config", str(path)], needle)


def test_odd_paths_give_one_line(tmp_path, capsys, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("")
    _refused(capsys, ["config", "--config", str(blocker / "c.toml")], "is a file, not a folder")
    _refused(capsys, ["config", "--config", str(tmp_path / ("n" * 300 + ".toml"))],
             "File name too long")
    _refused(capsys, ["config", "--config", "/dev/zero"], "not a regular file")
    readable = tmp_path / "ok.toml"
    readable.write_text("seed = 1\n")

    def denied(self, *a, **k):
        raise PermissionError(13, "Permission denied", str(self))
    monkeypatch.setattr(Path, "open", denied)
    _refused(capsys, ["config", "--config", str(readable)], "Permission denied")


def test_every_model_float_is_bounded(tmp_path, capsys):
    """1e300 overflows the float32 weights (and 1e-300 widths divide by zero): every float of
    the model has a sane upper bound, refused in one line."""
    for key in [k for k in FLOAT_KEYS if k.startswith("model.")]:
        path = tmp_path / "c.toml"
        path.write_text(_toml(key, "1e300"))
        _refused(capsys, ["config", "--config", str(path)], key.rpartition(".")[2])


@pytest.mark.parametrize("cmd", [["run", "--out"], ["run", "--resume"], ["build-assets", "--out"],
                                 ["drive", "--route", "left", "--out"]])
def test_paths_the_system_refuses_give_one_line(tmp_path, capsys, monkeypatch, cmd):
    monkeypatch.chdir(tmp_path)
    cfg = tmp_path / "k.toml"
    cfg.write_text('world = "kinematic"\n' + SHORT)
    extra = [] if "--resume" in cmd else ["--config", str(cfg)]
    line = _refused(capsys, [*cmd, "x" * 300, *extra])
    assert "too long" in line


def test_drive_to_the_start_itself_is_refused(tmp_path, capsys):
    _refused(capsys, ["drive", "--route", "base", "--out", str(tmp_path / "d")],
             "the start itself")


@pytest.mark.parametrize("args,needle", [
    (["run", "--seed", "-1"], "not a seed"),
    (["drive", "--route", "left", "--out", "d", "--seed", "-5"], "not a seed"),
    (["perception-bench", "--seed", "-1"], "not a seed"),
    (["perception-bench", "--poses", "0"], "out of range"),
    (["sweep", "--seeds", "0-99999999999", "--out", "s"], "more than 100000 seeds"),
    (["sweep", "--seeds", "0-1", "--out", "s", "--jobs", "0"], "out of range"),
    (["sweep", "--seeds", "0-1", "--out", "s", "--figures-to", "s"], "sweep folder itself"),
    (["view", "x.rrd", "--port", "70000"], "out of range"),
    (["run", "--bogus"], "unrecognized arguments"),
    (["nosuchcommand"], "invalid choice"),
    ([], "required"),
])
def test_bad_flags_give_one_line(tmp_path, capsys, monkeypatch, args, needle):
    monkeypatch.chdir(tmp_path)
    capsys.readouterr()
    with pytest.raises(SystemExit) as exc:
        main(args)
        raise SystemExit(2)
    err = capsys.readouterr().err.strip().splitlines()
    assert exc.value.code == 2 and len(err) == 1 and needle in err[0], err
    assert not (tmp_path / "s").exists()


def test_single_file_writers_refuse_a_strangers_file(tmp_path, capsys):
    foreign = tmp_path / "mine.rrd"
    foreign.write_text("my own notes")
    cfg = tmp_path / "k.toml"
    cfg.write_text('world = "kinematic"\n' + SHORT)
    _refused(capsys, ["run", "--config", str(cfg), "--out", str(tmp_path / "o"),
                      "--record", str(foreign)], "not written by tamwg")
    assert foreign.read_text() == "my own notes"
    drive = tmp_path / "d"
    drive.mkdir()
    (drive / "drive.json").write_text('{"kind": "someone else"}')
    _refused(capsys, ["drive", "--route", "left", "--out", str(drive), "--no-images"],
             "not written by tamwg")
    figs = tmp_path / "figs"
    figs.mkdir()
    (figs / "learning_curves.png").write_bytes(b"\x89PNG\r\n\x1a\n a photo")
    _refused(capsys, ["sweep", "--seeds", "0", "--out", str(tmp_path / "s"), "--world",
                      "kinematic", "--figures-to", str(figs)], "not written by tamwg")
    assert not list((tmp_path / "s").glob("seed-*"))


# --- no hangs ----------------------------------------------------------------------------
def _physics(tmp_path: Path, extra: str) -> Path:
    path = tmp_path / "p.toml"
    path.write_text('[perception]\ncameras = false\n' + SHORT + extra)
    return path


def test_a_turn_that_never_settles_ends_at_the_physics_step_limit(tmp_path):
    """Tolerances no heading meets and a 10-minute turn timeout: the step limit ends it."""
    path = _physics(tmp_path, "[controller]\nheading_tol_deg = 1e-9\nrate_tol_dps = 1e-9\n"
                    "turn_timeout_s = 600.0\n[trial]\nmax_trial_physics_steps = 3000\n")
    assert main(["run", "--quiet", "--config", str(path), "--out", str(tmp_path / "o")]) == 0
    rec = json.loads((tmp_path / "o" / "trials.jsonl").read_text())
    assert rec["outcome"] == "step_limit"


def test_the_wall_clock_limit_ends_a_slow_trial(tmp_path):
    path = _physics(tmp_path, "[controller]\nheading_tol_deg = 1e-9\nrate_tol_dps = 1e-9\n"
                    "turn_timeout_s = 600.0\n[trial]\nmax_trial_wall_s = 0.3\n")
    # A turn that never settles (600 s timeout): only the 0.3 s wall-clock limit ends it.
    assert main(["run", "--quiet", "--config", str(path), "--out", str(tmp_path / "o")]) == 0
    rec = json.loads((tmp_path / "o" / "trials.jsonl").read_text())
    assert rec["outcome"] == "wall_limit"


def test_world_limits_stop_steps_and_wall_clock(world):
    from tamwg_mj.errors import TrialStopped

    world.reset(seed=0)
    world.set_limits(max_steps=10)
    world.step(0.0, 0.0)
    world.step(0.0, 0.0)                    # 10 steps: at the limit, not past it
    with pytest.raises(TrialStopped, match="step_limit"):
        world.step(0.0, 0.0)
    world.reset(seed=0)
    world.set_limits(deadline=time.perf_counter() - 1)
    with pytest.raises(TrialStopped, match="wall_limit"):
        world.step(0.0, 0.0)
    world.set_limits()


# --- signals ------------------------------------------------------------------------------
def _cli(*args: str, **kw) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "tamwg_mj.cli", *args],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, **kw)


def _startup_s() -> float:
    """How long the interpreter takes to start and import the package here and now: an
    interrupt before that lands in Python's own start-up (site, the editable finder), not in
    tamwg's code, and a loaded machine stretches it past the delays below."""
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", "import tamwg_mj"], check=True)
    return time.perf_counter() - t0


@pytest.mark.parametrize("delay", [0.15, 0.4, 0.8, 1.5])
def test_sigint_at_any_moment_prints_one_line(tmp_path, delay):
    startup = _startup_s()
    proc = _cli("run", "--quiet", "--world", "kinematic", "--out", str(tmp_path / "o"))
    time.sleep(startup + delay)
    proc.send_signal(signal.SIGINT)
    err = proc.communicate(timeout=60)[1]
    assert "Traceback" not in err, err
    # 130, or killed by SIGINT after the message: CPython does that when the interrupt hit
    # code an extension module ran through PyRun_* (its "unhandled interrupt" flag stays set).
    assert proc.returncode in (0, 130, -signal.SIGINT), err
    assert proc.returncode == 0 or err.strip().splitlines() == ["tamwg: interrupted"], err


@pytest.mark.parametrize("other_thread", [False, True])
def test_a_ctrl_c_while_the_program_exits_says_nothing_and_changes_nothing(other_thread):
    # The command has finished: a SIGINT in the interpreter's shutdown (here from an atexit
    # callback) neither kills it by the signal nor prints a traceback, also while another
    # thread lives on (the recorder's do), which the kernel may hand the signal to.
    code = ("import atexit, os, signal, threading, time\n"
            "from tamwg_mj import cli\n"
            "cli.main = lambda: 0\n"
            + ("threading.Thread(target=time.sleep, args=(60,), daemon=True).start()\n"
               if other_thread else "")
            + "atexit.register(lambda: os.kill(os.getpid(), signal.SIGINT))\n"
            "cli.entry()\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert (proc.returncode, proc.stderr) == (0, "")


def _workers(out: Path) -> list[int]:
    """The processes writing a seed's log under ``out`` (a worker's output is its log, whether
    it was forked from the sweep's warm server or started as its own interpreter)."""
    pids = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            target = os.readlink(f"/proc/{pid}/fd/1")
        except OSError:
            continue
        if target.startswith(str(out) + os.sep) and target.endswith("worker.log"):
            pids.append(int(pid))
    return pids


def test_sigterm_to_a_sweep_stops_its_workers(tmp_path):
    out = tmp_path / "s"
    proc = _cli("sweep", "--seeds", "0-3", "--jobs", "2", "--out", str(out))
    deadline = time.monotonic() + 60
    while not _workers(out) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert _workers(out), "no worker started"
    proc.send_signal(signal.SIGTERM)
    err = proc.communicate(timeout=60)[1]
    assert proc.returncode == 143 and "terminated" in err and "Traceback" not in err, err
    time.sleep(0.5)
    assert _workers(out) == []
