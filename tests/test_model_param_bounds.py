"""The model parameters' documented ranges, at their edges (tamwg_mj/model/params.py).

Each check's message states its range ("must be in [0, 1]", "must be > 0", ...): a value on a
closed edge is accepted, one just past any edge is refused with the key it names.
"""

from __future__ import annotations

import pytest

from tamwg_mj.errors import ConfigError
from tamwg_mj.model.params import (ActionParams, DriveParams, FDLParams, SchemaParams,
                                   TAMParams, WGParams)

EPS = 1e-9

# (class, field, values accepted, values refused)
CASES = [
    (DriveParams, "max_hunger", [0.6, 1e6], [0.0, 1e6 * (1 + EPS)]),   # initial 0.6 <= max
    (DriveParams, "alpha", [0.0, 1.0], [-EPS, 1 + EPS]),
    (DriveParams, "reduction", [0.0, 1.0], [-EPS, 1 + EPS]),
    (DriveParams, "incentive", [0.0, 1.0], [-EPS, 1 + EPS]),
    (DriveParams, "initial", [0.0, 1.0], [-EPS, 1 + EPS]),   # [0, max_hunger = 1]
    (FDLParams, "connectivity", [1e-3, 1.0], [1e-3 * (1 - EPS), 1 + EPS]),
    (FDLParams, "learning_rate", [0.0, 100.0], [-EPS, 100 + EPS]),
    (FDLParams, "winners", [1, 80], [0, 81]),                 # (0, units / neighbourhoods]
    (FDLParams, "neighbourhoods", [1, 20], [0]),
    (SchemaParams, "affordance_decay", [0.0, 0.999], [-EPS, 1.0]),
    (SchemaParams, "affordance_threshold", [EPS, 1.0], [0.0, 1 + EPS]),
    (SchemaParams, "affordance_max_looks", [1], [0]),
    (SchemaParams, "drl_size", [20], [19]),
    (SchemaParams, "affordance_sigma", [0.01, 1000.0], [0.01 * (1 - EPS), 1000 * (1 + EPS)]),
    (SchemaParams, "landmark_max_distance", [0.01, 1e4], [0.0, 1e4 * (1 + EPS)]),
    (SchemaParams, "ipcl_gains", [(0.0, 0.0, 1.0), (1e6, 0.0, 0.0)],
     [(0.0, 0.0, 0.0), (-EPS, 1.0, 1.0), (1e6 * (1 + EPS), 1.0, 1.0)]),
    (TAMParams, "similarity", [EPS, 1.0], [0.0, 1 + EPS]),
    (TAMParams, "gamma", [0.0, 1.0], [-EPS, 1 + EPS]),
    (TAMParams, "trace_decay", [0.0, 1.0], [-EPS, 1 + EPS]),
    (TAMParams, "critic_rate", [0.0, 100.0], [-EPS, 100 + EPS]),
    (TAMParams, "no_food_penalty", [0.0, 1e6], [-EPS]),
    (TAMParams, "weight_limit", [1e-6, 1e6], [0.0]),
    (WGParams, "merge_similarity", [0.8, 1.0], [0.8 - EPS, 1 + EPS]),   # [similarity, 1]
    (WGParams, "recognition_radius", [1e-3, 1e6], [0.0, 1e-3 * (1 - EPS)]),
    (WGParams, "path_depth", [1, 64], [0, 65]),
    (WGParams, "path_discount", [0.0, 1.0], [-EPS, 1 + EPS]),
    (WGParams, "node_rate", [0.0, 100.0], [-EPS, 100 + EPS]),
    (WGParams, "in_place_m", [0.0, 10.0], [-EPS, 10 + EPS]),
    (ActionParams, "step_length", [1e-3, 100.0], [0.0, 100 + EPS]),
    (ActionParams, "stop_distance", [0.0, 100.0], [-EPS, 100 + EPS]),
    (ActionParams, "noise_wg", [0.0, 1e6], [-EPS, 1e6 * (1 + EPS)]),
    (ActionParams, "stimulus_sigma", [0.01, 1000.0], [0.0]),
]


@pytest.mark.parametrize("cls, name, ok, bad", CASES,
                         ids=[f"{c.__name__}.{n}" for c, n, _, _ in CASES])
def test_edges_are_accepted_and_values_past_them_refused(cls, name, ok, bad) -> None:
    for value in ok:
        assert getattr(cls(**{name: value}), name) == value
    for value in bad:
        with pytest.raises(ConfigError) as err:
            cls(**{name: value})
        assert err.value.key == name, (name, value, err.value)


def test_units_must_split_evenly_into_neighbourhoods() -> None:
    FDLParams(units=30, neighbourhoods=3, winners=10)
    with pytest.raises(ConfigError, match="multiple of neighbourhoods") as err:
        FDLParams(units=31, neighbourhoods=3, winners=10)
    assert err.value.key == "units"


def test_initial_hunger_is_bounded_by_the_maximum_not_by_one() -> None:
    assert DriveParams(max_hunger=20.0, initial=20.0).initial == 20.0
    with pytest.raises(ConfigError) as err:
        DriveParams(max_hunger=20.0, initial=20.5)
    assert err.value.key == "initial"


def test_the_messages_name_the_range_and_the_value() -> None:
    with pytest.raises(ConfigError) as err:
        TAMParams(actor_rate=-1.0)
    assert str(err.value) == "config key 'actor_rate': must be in [0, 100], got -1.0"
    with pytest.raises(ConfigError) as err:
        SchemaParams(landmark_max_distance=0.0)
    assert str(err.value) == "config key 'landmark_max_distance': must be in [0.01, 10000] m, got 0.0"
