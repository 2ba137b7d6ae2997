"""MotivationalS and ActionSelectionS [paper 2.3, 3.16, 3.17]."""

import numpy as np

from tamwg_mj.model.motivation import ActionSelectionS, MotivationalS, action_affordances
from tamwg_mj.model.params import ActionParams, TAMParams, WGParams


def _mot(noise=0.0, seed=0):
    return MotivationalS(ActionParams(noise_tam=noise, noise_wg=noise), TAMParams(), WGParams(),
                         2.0, np.random.default_rng(seed))


def test_total_input_is_the_sum_of_fields():
    f = _mot(noise=0.2)([90, -90, 180], 2, np.arange(8) / 10, np.ones(8) / 5, 90.0, 0.8)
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
