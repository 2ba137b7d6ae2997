"""The compiled feature detector step (tamwg_mj.accel) against the numpy reference."""

import builtins
import importlib.util
import json

import numpy as np
import pytest

from tamwg_mj.accel import fdl_kernel
from tamwg_mj.cli import main
from tamwg_mj.config.run import load_run_config
from tamwg_mj.errors import UserError
from tamwg_mj.model.fdl import FeatureDetectorLayer
from tamwg_mj.model.params import FDLParams
from tamwg_mj.runner.experiment import build_agent, run_experiment

KERNEL = fdl_kernel("numba")


def _pair(n_in, seed=0, **kw):
    """The same layer twice: numpy reference and compiled kernel."""
    params = FDLParams(**kw)
    ref = FeatureDetectorLayer("ref", n_in, params, np.random.default_rng(seed))
    fast = FeatureDetectorLayer("fast", n_in, params, np.random.default_rng(seed), KERNEL)
    return ref, fast


def _patterns(n_in, k, steps, seed):
    """k active inputs; as many others negative, which are inactive (only x > 0 is)."""
    rng = np.random.default_rng(seed)
    for _ in range(steps):
        x = np.zeros(n_in)
        cells = rng.choice(n_in, min(2 * k, n_in), replace=False)
        x[cells[:k]] = rng.random(k) + 0.05
        x[cells[k:]] = -rng.random(cells.size - k)
        yield x


@pytest.mark.parametrize("n_in,k", [(80, 12), (160, 30), (1200, 300), (2500, 115)])
def test_kernel_steps_as_the_numpy_layer(n_in, k):
    ref, fast = _pair(n_in, learning_rate=0.01)   # 10x the default rate: learning shows
    for x in _patterns(n_in, k, 60, seed=n_in):
        assert np.array_equal(fast(x), ref(x))     # same winners, same rank codes
    # The factors are the same float32 products; only the float32 activation sums (and so
    # the weight sums' growth) may differ in their last bits.
    assert np.array_equal(fast.w, ref.w)
    assert np.allclose(fast.colsum, ref.colsum, rtol=1e-8, atol=0)
    assert not np.allclose(ref.w, _pair(n_in)[0].w)   # the weights did learn


def test_kernel_breaks_ties_by_index_like_the_stable_sort():
    ref, fast = _pair(80)
    for layer in (ref, fast):                      # every unit equally connected
        layer.w[...] = 1.0
        layer.colsum[...] = 80.0
    x = np.zeros(80)
    x[:5] = 1.0
    y_ref, y_fast = ref(x, learn=False), fast(x, learn=False)
    assert np.array_equal(y_fast, y_ref)
    assert np.array_equal(np.flatnonzero(y_fast[:80]), np.arange(20))   # first 20 win
    assert y_fast[0] == 1.0 and y_fast[19] == 0.05


def test_kernel_no_input_no_output_no_learning():
    _, fast = _pair(80)
    w, colsum = fast.w.copy(), fast.colsum.copy()
    assert not fast(np.zeros(80)).any()
    assert np.array_equal(fast.w, w) and np.array_equal(fast.colsum, colsum)


def test_kernel_learn_false_leaves_weights():
    _, fast = _pair(160)
    w = fast.w.copy()
    fast(next(_patterns(160, 20, 1, 0)), learn=False)
    assert np.array_equal(fast.w, w)


def test_both_backends_run_the_kinematic_paper_alike(tmp_path):
    runs = {}
    for backend in ("numba", "numpy"):
        cfg = load_run_config(None, {"seed": 3, "world": "kinematic", "fdl_backend": backend})
        run_experiment(cfg, tmp_path / backend)
        runs[backend] = [{k: v for k, v in json.loads(line).items() if k != "wall_time_s"}
                         for line in (tmp_path / backend / "trials.jsonl").read_text().split("\n")
                         if line]
    assert runs["numba"] == runs["numpy"]


def test_kernel_refuses_an_input_of_the_wrong_size():
    _, fast = _pair(80)
    with pytest.raises(ValueError, match="79 inputs, the layer has 80"):
        fast(np.ones(79))


def test_the_run_config_picks_the_backend(tmp_path):
    for backend, compiled in (("numba", True), ("numpy", False)):
        agent = build_agent(load_run_config(None, {"fdl_backend": backend}))
        assert all((layer.kernel is not None) == compiled for layer in agent.layers)
    out = tmp_path / "run"
    assert main(["run", "--world", "kinematic", "--fdl-backend", "numpy", "--out", str(out),
                 "--quiet"]) == 0
    assert load_run_config(out / "config.toml").fdl_backend == "numpy"
    assert main(["run", "--resume", str(out), "--fdl-backend", "numba"]) == 2


def test_a_missing_numba_stops_a_command_before_it_writes(tmp_path, monkeypatch, capsys):
    real_find_spec = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "numba" else real_find_spec(name, *a))
    rrd = tmp_path / "run.rrd"
    for argv in (["run", "--out", str(tmp_path / "run"), "--record", str(rrd)],
                 ["sweep", "--seeds", "0-1", "--out", str(tmp_path / "sweep")],
                 ["bench", "--world", "kinematic"]):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "pip install numba" in err[0]
    assert list(tmp_path.iterdir()) == []


def test_backend_names_and_a_missing_numba(monkeypatch):
    assert fdl_kernel("numpy") is None
    with pytest.raises(UserError, match="must be one of"):
        fdl_kernel("cuda")
    real_import = builtins.__import__

    def no_numba(name, *args, **kw):
        if name == "numba" or name.startswith("tamwg_mj.accel.fdl_numba"):
            raise ImportError("No module named 'numba'")
        return real_import(name, *args, **kw)

    monkeypatch.setattr(builtins, "__import__", no_numba)
    with pytest.raises(UserError, match="pip install numba.*fdl_backend = \"numpy\""):
        fdl_kernel("numba")


def test_a_kernel_numba_cannot_cache_says_how_to_run(monkeypatch):
    real_import = builtins.__import__

    def no_cache(name, *args, **kw):
        if name.startswith("tamwg_mj.accel.fdl_numba"):
            raise RuntimeError("cannot cache function 'fdl_step': no locator available\nmore")
        return real_import(name, *args, **kw)

    monkeypatch.setattr(builtins, "__import__", no_cache)
    with pytest.raises(UserError, match=r"no locator available\); give numba a writable "
                                        r"NUMBA_CACHE_DIR or set fdl_backend = \"numpy\""):
        fdl_kernel("numba")
