"""MotivationalS and ActionSelectionS [paper 2.3, 3.16, 3.17]."""

import numpy as np
import pytest

from tamwg_mj.model.motivation import ActionSelectionS, MotivationalS, action_affordances
from tamwg_mj.model.params import ActionParams, TAMParams, WGParams


def _mot(noise=0.0, seed=0):
    return MotivationalS(ActionParams(noise_tam=noise, noise_wg=noise), TAMParams(), WGParams(),
                         2.0, np.random.default_rng(seed))


def test_fields_sit_where_the_paper_puts_them():
    # North (2), left and right afforded, food seen to the left, TAM expects west (4), WG east.
    tam = np.zeros(8)
    tam[4] = 0.7
    wg = np.zeros(8)
    wg[0] = 0.4
    f = _mot(noise=0.2)([90, -90, 180], 2, tam, wg, 90.0, 0.8)
    assert np.argmax(f.af) in (22, 58) and f.af[4] == 0.0      # no U-turn bump: not the only way
    assert np.argmax(f.st) == 22 and f.st.max() == pytest.approx(0.6 * 0.8)
    assert np.argmax(f.re_tam) == 22 and f.re_tam.max() == pytest.approx(0.7)
    assert np.argmax(f.re_wg) == 58 and f.re_wg.max() == pytest.approx(0.4)
    for noise in (f.noise_tam, f.noise_wg):
        assert noise.min() >= 0.0 and noise.max() <= 0.2 and noise.std() > 0
    assert not np.array_equal(f.noise_tam, f.noise_wg)
    assert np.allclose(f.total, f.af + f.st + f.re_tam + f.noise_tam + f.re_wg + f.noise_wg)


def test_u_turn_only_when_it_is_the_only_option():
    assert action_affordances([0, 180]) == [0]
    assert action_affordances([180]) == [180]


def test_winner_follows_expectation_and_food():
    sel = ActionSelectionS(ActionParams())
    clear = {90: 1.75, -90: 1.75, 180: 2.0}
    tam = np.zeros(8)
    tam[4] = 0.8                                    # west is expected to pay
    f = _mot()([90, -90, 180], 2, tam, np.zeros(8), None, 1.0)
    a = sel(f, [90, -90, 180], clear, 2)
    assert (a.turn_deg, a.direction) == (90, 4) and a.displacement_m == 0.5
    f = _mot()([90, -90, 180], 2, np.zeros(8), np.zeros(8), -90.0, 1.0)   # food to the right
    assert sel(f, [90, -90, 180], clear, 2).turn_deg == -90


def test_winner_is_always_an_afforded_turn_and_noise_breaks_ties():
    sel = ActionSelectionS(ActionParams())
    turns = []
    for seed in range(40):
        f = _mot(noise=0.25, seed=seed)([90, -90, 180], 2, np.zeros(8), np.zeros(8), None, 1.0)
        turns.append(sel(f, [90, -90, 180], {90: 2, -90: 2, 180: 2}, 2).turn_deg)
    assert set(turns) == {90, -90}


def test_displacement_stops_short_of_the_wall():
    sel = ActionSelectionS(ActionParams(step_length=0.5, stop_distance=0.25))
    f = _mot()([0, 180], 2, np.zeros(8), np.zeros(8), None, 1.0)
    assert sel(f, [0, 180], {0: 0.6, 180: 2.0}, 2).displacement_m == 0.35
    assert sel(f, [0, 180], {0: 0.3, 180: 2.0}, 2).displacement_m == 0.0


@pytest.mark.parametrize("lesion,cut,kept", [("wg", "re_wg", "re_tam"), ("tam", "re_tam", "re_wg")])
def test_a_lesion_cuts_one_learners_term_and_its_noise(lesion, cut, kept):
    tam, wg = np.zeros(8), np.zeros(8)
    tam[4], wg[0] = 0.7, 0.4
    args = ([90, -90, 180], 2, tam, wg, None, 0.8)
    intact = _mot(noise=0.2, seed=3)(*args)
    m = MotivationalS(ActionParams(noise_tam=0.2, noise_wg=0.2), TAMParams(), WGParams(), 2.0,
                      np.random.default_rng(3), lesion)
    f = m(*args)
    noise = "noise_" + cut.split("_")[1]
    assert not getattr(f, cut).any() and not getattr(f, noise).any()
    assert np.array_equal(getattr(f, kept), getattr(intact, kept))
    other = "noise_" + kept.split("_")[1]
    assert np.array_equal(getattr(f, other), getattr(intact, other))    # the same noise draws
    assert np.allclose(f.total, intact.total - getattr(intact, cut) - getattr(intact, noise))


@pytest.mark.parametrize("a_tam,a_wg", [(0.0, 0.9), (0.9, 0.0), (0.3, 2.0)])
def test_each_noise_has_its_own_amplitude_and_all_terms_sum_to_i(a_tam, a_wg):
    """noise_tam ~ U(0, a_tam) and noise_wg ~ U(0, a_wg) per cell, and
    I = AF + ST + (RE_TAM + noise_tam) + (RE_WG + noise_wg) [paper 3.16]."""
    tam, wg = np.zeros(8), np.zeros(8)
    tam[4], wg[0] = 0.7, 0.4
    m = MotivationalS(ActionParams(noise_tam=a_tam, noise_wg=a_wg), TAMParams(), WGParams(), 2.0,
                      np.random.default_rng(5))
    f = m([90, -90, 180], 2, tam, wg, 30.0, 0.8)
    for noise, a in ((f.noise_tam, a_tam), (f.noise_wg, a_wg)):
        assert noise.min() >= 0.0 and noise.max() <= a
        assert noise.max() >= 0.8 * a                  # 80 draws reach near the top
    assert f.st.any() and f.re_tam.any() and f.re_wg.any()
    assert np.allclose(f.total, f.af + f.st + f.re_tam + f.noise_tam + f.re_wg + f.noise_wg)
