"""Feature detector layers [paper 3.4; reference 3]."""

import numpy as np
import pytest

from tamwg_mj.model.fdl import FeatureDetectorLayer, similarity
from tamwg_mj.model.params import FDLParams


def _layer(n_in=80, seed=0, **kw):
    return FeatureDetectorLayer("t", n_in, FDLParams(**kw), np.random.default_rng(seed))


def _pattern(rng, n=80, k=12):
    x = np.zeros(n)
    x[rng.choice(n, k, replace=False)] = rng.random(k) + 0.2
    return x


def test_shape_neighbourhoods_and_rank_code():
    layer = _layer()
    y = layer(_pattern(np.random.default_rng(1)))
    assert y.shape == (400,)
    for h in range(5):
        hood = y[h * 80:(h + 1) * 80]
        assert np.count_nonzero(hood) == 20
        assert sorted(hood[hood > 0]) == sorted((20 - np.arange(20)) / 20)


def test_connectivity_about_half():
    layer = _layer()
    frac = np.count_nonzero(layer.normalized_weights()) / (80 * 400)
    assert 0.45 < frac < 0.55


def test_hebbian_weights_stay_normalised():
    layer = _layer(learning_rate=0.05)
    rng = np.random.default_rng(2)
    before = layer.normalized_weights().copy()
    for _ in range(50):
        layer(_pattern(rng))
    w = layer.normalized_weights()
    assert np.allclose(w.sum(axis=0), 1.0, atol=1e-5)
    assert not np.allclose(w, before)            # learning did change them


def test_repeated_pattern_activates_same_units():
    layer = _layer()
    rng = np.random.default_rng(3)
    x = _pattern(rng)
    y1 = layer(x)
    for _ in range(20):
        layer(_pattern(rng))                     # other patterns in between
    y2 = layer(x)
    assert similarity(y2, y1) > 0.9
    other = layer(_pattern(np.random.default_rng(99)))
    assert similarity(other, y1) < similarity(y2, y1)


def test_similar_pattern_activates_mostly_the_same_units():
    layer = _layer()
    rng = np.random.default_rng(4)
    x = _pattern(rng, k=20)
    y = layer(x, learn=False)
    x2 = x.copy()
    x2[np.flatnonzero(x)[0]] = 0.0               # drop one of 20 active inputs
    assert similarity(layer(x2, learn=False), y) > 0.7


@pytest.mark.parametrize("rate,gain", [(0.0, 0.0), (0.05, 0.08)])
def test_learning_makes_a_pattern_more_stable(rate, gain):
    """30 presentations of x make a noisy x activate more of x's units (measured: 0.83 ->
    0.96 at rate 0.05); with learning off nothing changes."""
    layer = _layer(learning_rate=rate)
    rng = np.random.default_rng(5)
    x = _pattern(rng)
    noisy = x + 0.3 * _pattern(rng)
    before = similarity(layer(noisy, learn=False), layer(x, learn=False))
    for _ in range(30):
        layer(x)
    after = similarity(layer(noisy, learn=False), layer(x, learn=False))
    assert after >= before + gain if rate else after == before


def test_one_hebbian_step_at_the_default_rate():
    """w_ij *= 1 + rate * x_i * y_j on the winners, rate 0.001 [reference 3], then each unit's
    weights are read normalised to sum 1."""
    layer = FeatureDetectorLayer("t", 80, FDLParams(), np.random.default_rng(0))
    x = _pattern(np.random.default_rng(1))
    w0 = layer.w.astype(float).copy()
    y = layer(x)
    want = w0 * (1.0 + 0.001 * x[:, None] * y[None, :])
    assert np.allclose(layer.w, want, rtol=1e-6, atol=0)
    assert np.allclose(layer.normalized_weights().sum(axis=0), 1.0)


def test_no_input_no_output_and_no_learning():
    layer = _layer()
    before = layer.normalized_weights().copy()
    y = layer(np.zeros(80))
    assert not y.any()
    assert np.array_equal(layer.normalized_weights(), before)
