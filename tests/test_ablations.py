"""What each part of TAM-WG does to the reversal, pinned on four kinematic seeds.

The default protocol (8 habituation, 15 training trials with food left, 40 testing trials with
food right), run whole per variant and seed. Each variant removes one part of the model by
configuration only, so the code under test is the same in every column; a bug that removes a
part in the code makes the intact rat look like the ablated one, and these tests fail.

Figures measured on seeds 0-3 (and 0-7) when these bands were set, testing trials to criterion:
intact 20 22 15 19; WG lesioned 5 7 6 8; no ST 22 28 19 28; no noise 19 20 20 20; the sated rat
(hunger held at 0.1) reaches the training criterion late or never. The bands leave a margin of
a few trials around these; docs/model.md ("The reversal's shape") gives the mechanism.
"""

from __future__ import annotations

import statistics
from dataclasses import dataclass
from pathlib import Path

import pytest

from tamwg_mj.config.run import load_run_config
from tamwg_mj.runner.experiment import run_experiment

SEEDS = (0, 1, 2, 3)
FROZEN = {"model.drive.alpha": 0.0, "model.drive.reduction": 0.0, "model.drive.incentive": 0.0}
VARIANTS: dict[str, dict[str, object]] = {
    "intact": {},
    "wg_lesion": {"model.lesion": "wg"},            # RE_WG and its noise cut from I
    "no_st": {"model.action.stimulus_gain": 0.0},   # the food stimulus ST cut from I
    "no_noise": {"model.action.noise_tam": 0.0, "model.action.noise_wg": 0.0},
    "sated": {"model.drive.initial": 0.1, **FROZEN},  # hunger held low: little to learn for
}


@dataclass(frozen=True)
class Outcome:
    training: list[str]
    testing: list[str]
    training_criterion: int | None
    testing_criterion: int | None
    nodes_after_habituation: int

    @property
    def perseveration(self) -> int:
        """Testing trials on the old (left) arm before the first right choice."""
        return next((i for i, c in enumerate(self.testing) if c == "right"), len(self.testing))


class Runs:
    """Each (variant, seed) run once per module, on demand."""

    def __init__(self, root: Path) -> None:
        self.root, self.cache = root, {}

    def __call__(self, variant: str, seed: int) -> Outcome:
        key = (variant, seed)
        if key not in self.cache:
            cfg = load_run_config(None, {"world": "kinematic", "seed": seed}, VARIANTS[variant])
            ph = run_experiment(cfg, self.root / f"{variant}-{seed}")["phases"]
            self.cache[key] = Outcome(
                ph["training"]["choices"], ph["testing"]["choices"],
                ph["training"]["trials_to_criterion"], ph["testing"]["trials_to_criterion"],
                ph["habituation"]["wg_nodes_end"])
        return self.cache[key]

    def all(self, variant: str) -> list[Outcome]:
        return [self(variant, s) for s in SEEDS]


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> Runs:
    return Runs(tmp_path_factory.mktemp("ablations"))


def _criteria(outcomes: list[Outcome]) -> list[int]:
    # A run that never reaches criterion counts as the phase's length plus one.
    return [o.testing_criterion or len(o.testing) + 1 for o in outcomes]


def test_the_intact_rat_reverses_gradually_inside_the_experiments_bands(runs):
    intact = runs.all("intact")
    ttc = _criteria(intact)
    assert 15 <= statistics.median(ttc) <= 25, ttc
    assert max(ttc) - min(ttc) >= 3, ttc                         # seeds differ
    for o in intact:
        assert o.nodes_after_habituation == 7
        assert o.testing[:3].count("left") >= 2, o.testing        # perseveration first
        assert o.testing[30:40].count("right") >= 8, o.testing    # then the new arm
        assert o.perseveration >= 8, o.testing
        assert o.training_criterion is not None and o.training_criterion <= 5


def test_without_the_world_graph_the_reversal_is_abrupt_and_early(runs):
    """TAM alone unlearns only its own actor (Guazzelli's fornix-lesioned rats): at least 8
    trials sooner in median, and it turns right within the first 6 testing trials."""
    intact, lesioned = _criteria(runs.all("intact")), _criteria(runs.all("wg_lesion"))
    assert statistics.median(lesioned) <= statistics.median(intact) - 8, (intact, lesioned)
    assert all(a < b for a, b in zip(lesioned, intact)), (intact, lesioned)
    assert all(o.perseveration <= 5 for o in runs.all("wg_lesion"))


def test_without_the_food_stimulus_the_reversal_is_slower(runs):
    """ST pulls the rat towards food it sees from the junction: without it the new arm is
    found only through learning, at least 2 trials later in median and never sooner."""
    intact, blind = _criteria(runs.all("intact")), _criteria(runs.all("no_st"))
    assert statistics.median(blind) >= statistics.median(intact) + 2, (intact, blind)
    assert all(b >= a for a, b in zip(intact, blind)), (intact, blind)


def test_without_noise_every_seed_reverses_alike(runs):
    """Noise is what makes seeds differ: without it, the same trial to within 2."""
    quiet = _criteria(runs.all("no_noise"))
    assert max(quiet) - min(quiet) <= 2, quiet
    assert max(quiet) - min(quiet) < max(_criteria(runs.all("intact"))) - min(
        _criteria(runs.all("intact")))


def test_a_sated_rat_learns_the_food_arm_poorly(runs):
    """Reinforcement and ST are scaled by hunger (phv/mhv): held at 0.1, the rat chooses the
    food arm in training at least 0.25 less often than the intact rat."""
    def left_rate(outcomes: list[Outcome]) -> float:
        return statistics.mean(o.training.count("left") / len(o.training) for o in outcomes)

    intact, sated = left_rate(runs.all("intact")), left_rate(runs.all("sated"))
    assert intact >= 0.9 and sated <= intact - 0.25, (intact, sated)
