"""O'Keefe's measures over probe trials (tamwg_mj/sweep/probes.py)."""

from __future__ import annotations

import pytest

from tamwg_mj.sweep.probes import aggregate_probes, intermediate_choices, seed_probes, spearman


def test_intermediate_choices_between_the_goals():
    assert intermediate_choices([-90, -90, -45, 0, 90, 90]) == 2
    assert intermediate_choices([-90, 90]) == 0                         # an abrupt switch
    assert intermediate_choices([-90, 45, -90, 0, 45, 90]) == 2         # from the last -90
    assert intermediate_choices([-45, 0, 90]) == 2                      # no old-goal probe
    assert intermediate_choices([-90, None, 135, -45, 90]) == 1         # only -45..45 count
    assert intermediate_choices([-90, -45, 0]) is None                  # new goal never reached


def test_spearman():
    assert spearman([1, 2, 3, 4], [-90, -45, 0, 90]) == pytest.approx(1.0)
    assert spearman([1, 2, 3, 4], [90, 45, 0, -90]) == pytest.approx(-1.0)
    assert spearman([1, 2, 3], [-90, -90, 90]) == pytest.approx(0.866, abs=1e-3)  # ties
    assert spearman([1, 2], [0, 1]) is None and spearman([1, 2, 3], [5, 5, 5]) is None


def _trial(k, angle, probe=True):
    return {"phase": "reversal", "phase_trial": k, "probe": probe, "arm_angle_deg": angle}


def test_seeds_and_their_mean():
    a = seed_probes([_trial(1, 90, False), _trial(3, -90), _trial(6, 0), _trial(9, 90)])
    b = seed_probes([_trial(3, -90), _trial(6, -90), _trial(9, None)])
    assert a["reversal"]["phase_trials"] == [3, 6, 9] and a["reversal"]["intermediate"] == 1
    agg = aggregate_probes([a, b])["reversal"]
    assert agg["mean_angle"] == [-90.0, -45.0, 90.0]
    assert agg["intermediate"] == [1, None] and agg["intermediate_mean"] == 1.0
    assert agg["new_goal_reached"] == 1 and agg["spearman"][0] == pytest.approx(1.0)
