"""aggregate.json: the paper's headline figures over seeds, with 95% intervals, and the
per-trial choice rates behind the learning curves.

Phase roles come from the config, not from names: habituation is the food-free phase before
the first phase with food; training is the first phase with food, testing the second. The
"trained arm" is training's food arm (left in the paper), so ``testing_first3_trained``
counts choices of the trained arm while the food has already moved. The map is scored
against the maze's own ``expected_wg_nodes`` (7 for a T: 3 base + 2 per arm).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from tamwg_mj.config.run import PhaseConfig
from tamwg_mj.sweep.drives import aggregate_drives
from tamwg_mj.sweep.probes import aggregate_probes, seed_probes
from tamwg_mj.sweep.routes import DEFINITION as ROUTES_DEFINITION, aggregate_routes
from tamwg_mj.sweep.strategies import aggregate_strategies, seed_strategies
from tamwg_mj.sweep.stats import (POOLED_METHOD, T_METHOD, WILSON_METHOD, pooled_wilson,
                                  t_interval, wilson_interval)

FORMAT_VERSION = 3      # 3: fractions of trials pooled over seeds (pooled_wilson)
# Per-seed fractions of trials: each seed's (chosen, trials), pooled over seeds.
FRACTIONS = ("training_last5_correct", "testing_first3_trained", "testing_21_30_correct",
             "testing_31_40_correct")


@dataclass(frozen=True)
class SeedResult:
    """One finished seed: its summary.json and trials.jsonl lines."""

    seed: int
    summary: dict[str, Any]
    trials: list[dict[str, Any]]


@dataclass(frozen=True)
class Roles:
    habituation: str | None
    training: str | None
    testing: str | None
    trained_arm: str | None
    testing_arm: str | None


def phase_roles(phases: Sequence[PhaseConfig]) -> Roles:
    food = [p for p in phases if p.food != "none"]
    first_food = phases.index(food[0]) if food else len(phases)
    hab = next((p.name for p in phases[:first_food] if p.food == "none"), None)
    training = food[0] if food else None
    testing = food[1] if len(food) > 1 else None
    return Roles(hab, training and training.name, testing and testing.name,
                 training and training.food, testing and testing.food)


def read_seed(seed: int, folder: Path) -> SeedResult:
    summary = json.loads((folder / "summary.json").read_text())
    with (folder / "trials.jsonl").open() as fh:
        trials = [json.loads(line) for line in fh if line.strip()]
    return SeedResult(seed, summary, trials)


def _phase(result: SeedResult, name: str | None) -> list[dict[str, Any]]:
    # Probes are scored apart (sweep/probes.py): the curves and figures are the regular trials'.
    return [t for t in result.trials if t["phase"] == name and not t.get("probe")] if name \
        else []


def _count(trials: list[dict[str, Any]], arm: str | None) -> tuple[int, int] | None:
    """How many of ``trials`` chose ``arm``, and of how many."""
    return (sum(t["choice"] == arm for t in trials), len(trials)) if trials and arm else None


def seed_metrics(result: SeedResult, roles: Roles) -> dict[str, Any]:
    """The per-seed values the aggregate pools (None where the protocol has no such trials);
    the FRACTIONS as (trials choosing the arm, trials)."""
    hab = result.summary["phases"].get(roles.habituation, {}) if roles.habituation else {}
    training = _phase(result, roles.training)
    testing = _phase(result, roles.testing)
    late = [t for t in testing if 21 <= t["phase_trial"] <= 30]
    later = [t for t in testing if 31 <= t["phase_trial"] <= 40]
    ttc = result.summary["phases"].get(roles.testing, {}).get("trials_to_criterion") \
        if roles.testing else None
    before = testing[:ttc - 1] if ttc else testing
    return {
        "habituation_wg_nodes": hab.get("wg_nodes_end"),
        "expected_wg_nodes": result.summary.get("maze", {}).get("expected_wg_nodes"),
        "habituation_trials": hab.get("trials"),
        "training_last5_correct": _count(training[-5:], roles.trained_arm),
        "testing_first3_trained": _count(testing[:3], roles.trained_arm),
        "testing_21_30_correct": _count(late, roles.testing_arm),
        "testing_31_40_correct": _count(later, roles.testing_arm),
        "testing_food_before_criterion": (None if not testing or not roles.testing_arm else
                                          float(any(t["choice"] == roles.testing_arm
                                                    for t in before))),
        "testing_trials_to_criterion": ttc,
    }


def quartiles(values: list[int | None]) -> dict[str, Any]:
    """Median and quartiles of the seeds that reached criterion, and how many did not."""
    v = sorted(x for x in values if x is not None)
    if not v:
        return {"median": None, "q1": None, "q3": None, "iqr": None, "not_reached": len(values)}
    q1, med, q3 = (float(np.percentile(v, q)) for q in (25, 50, 75))
    return {"median": med, "q1": q1, "q3": q3, "iqr": q3 - q1,
            "not_reached": len(values) - len(v), "method": "numpy percentile (linear)"}


def _rise(curve: dict[str, Any], low: float = 0.2, high: float = 0.8) -> dict[str, Any]:
    """How gradually the seeds switch: the first trial whose share choosing the food arm is
    at least ``high``, the last trial before it at most ``low``, and the trials between."""
    share, trials = curve["chose_food"]["mean"], curve["trial"]
    up = next((i for i, m in enumerate(share) if m is not None and m >= high), None)
    if up is None:
        return {"low": low, "high": high, "last_low_trial": None, "first_high_trial": None,
                "trials": None}
    down = max((i for i in range(up) if share[i] is not None and share[i] <= low), default=None)
    return {"low": low, "high": high, "first_high_trial": trials[up],
            "last_low_trial": None if down is None else trials[down],
            "trials": None if down is None else trials[up] - trials[down]}


def _mean_stat(values: list[float | None]) -> dict[str, Any]:
    present = [v for v in values if v is not None]
    return {**t_interval(present), "method": T_METHOD, "values": values}


def _pooled_stat(counts: Sequence[tuple[int, int] | None]) -> dict[str, Any]:
    """The pooled proportion of the seeds' trials, its interval, and each seed's fraction."""
    present = [c for c in counts if c is not None]
    return {**pooled_wilson([s for s, _ in present], [n for _, n in present]),
            "method": POOLED_METHOD,
            "values": [None if c is None else round(c[0] / c[1], 6) for c in counts]}


def _seed_rate(values: Sequence[float | None]) -> dict[str, Any]:
    """A 0/1 outcome per seed: the share of seeds, Wilson over seeds, and the values."""
    present = [v for v in values if v is not None]
    return {**wilson_interval(int(sum(present)), len(present)), "method": WILSON_METHOD,
            "values": list(values)}


def _phase_count(result: SeedResult, phase: PhaseConfig) -> tuple[int, int] | None:
    """The phase's regular trials choosing its food arm, as its correct_rate counts them."""
    trials = _phase(result, phase.name)
    return _count(trials, phase.goal)


def _curve(results: Sequence[SeedResult], phase: str | None, food_arm: str | None,
           trained_arm: str | None) -> dict[str, Any]:
    """Per trial of a phase: the proportion of seeds choosing the food arm, and the trained
    arm (training's food arm)."""
    by_trial: dict[int, list[str]] = {}
    for r in results:
        for t in _phase(r, phase):
            by_trial.setdefault(t["phase_trial"], []).append(t["choice"])
    trials = sorted(by_trial)
    out: dict[str, Any] = {"phase": phase, "food_arm": food_arm, "trained_arm": trained_arm,
                           "trial": trials}
    for key, arm in (("chose_food", food_arm), ("chose_trained", trained_arm)):
        stats = [wilson_interval(sum(c == arm for c in by_trial[k]), len(by_trial[k]))
                 for k in trials]
        out[key] = {"mean": [s["mean"] for s in stats],
                    "ci95_lo": [s["ci95"][0] for s in stats],
                    "ci95_hi": [s["ci95"][1] for s in stats],
                    "n": [s["n"] for s in stats]}
    return out


def _choices(results: Sequence[SeedResult], phase: str) -> dict[str, Any]:
    """Every seed's choice on each trial of a phase (null: the seed had no such trial), and
    which trials are probes."""
    trials = [[t for t in r.trials if t["phase"] == phase] for r in results]
    numbers = sorted({t["phase_trial"] for ts in trials for t in ts})
    probe = {t["phase_trial"] for ts in trials for t in ts if t.get("probe")}
    rows = []
    for ts in trials:
        by = {t["phase_trial"]: t["choice"] for t in ts}
        rows.append([by.get(k) for k in numbers])
    return {"phase_trial": numbers, "probe": [k in probe for k in numbers], "by_seed": rows}


def aggregate(results: Sequence[SeedResult], phases: Sequence[PhaseConfig], world: str,
              failed: Sequence[int] = (), routes: Sequence[str] = ()) -> dict[str, Any]:
    """The aggregate of finished seeds (sorted by seed, so the order they finished in is
    moot); ``routes``: the maze's route names, scored when given (sweep/routes.py)."""
    results = sorted(results, key=lambda r: r.seed)
    roles = phase_roles(phases)
    per_seed = [seed_metrics(r, roles) for r in results]
    col = {k: [m[k] for m in per_seed] for k in (per_seed[0] if per_seed else {})}
    pairs = [(v, e) for v, e in zip(col.get("habituation_wg_nodes", []),
                                     col.get("expected_wg_nodes", [])) if v is not None]
    expected = wilson_interval(sum(v == e for v, e in pairs), len(pairs))
    out: dict[str, Any] = {
        "format_version": FORMAT_VERSION,
        "world": world,
        "seeds": [r.seed for r in results],
        "failed_seeds": sorted(failed),
        "phases": {"habituation": roles.habituation, "training": roles.training,
                   "testing": roles.testing, "trained_arm": roles.trained_arm,
                   "testing_arm": roles.testing_arm},
        "habituation_wg_nodes": col.get("habituation_wg_nodes", []),
        "habituation_wg_nodes_stats": _mean_stat(col.get("habituation_wg_nodes", [])),
        "expected_wg_nodes": col.get("expected_wg_nodes", []),
        "habituation_trials": col.get("habituation_trials", []),
        "habituation_expected_nodes_rate": {**expected, "method": WILSON_METHOD},
    }
    for key in FRACTIONS:
        out[key] = _pooled_stat(col.get(key, []))
    out["testing_food_before_criterion"] = _seed_rate(col.get("testing_food_before_criterion",
                                                              []))
    out["testing_criterion"] = quartiles(col.get("testing_trials_to_criterion", []))
    out["phase_correct_rate"] = {p.name: _pooled_stat([_phase_count(r, p) for r in results])
                                 for p in phases if p.goal != "none"}
    out["trials_to_criterion"] = {
        p.name: [r.summary["phases"][p.name]["trials_to_criterion"] for r in results]
        for p in phases if p.goal != "none"}
    out["curves"] = {
        "method": WILSON_METHOD,
        "training": _curve(results, roles.training, roles.trained_arm, roles.trained_arm),
        "testing": _curve(results, roles.testing, roles.testing_arm, roles.trained_arm),
    }
    out["testing_rise"] = _rise(out["curves"]["testing"])
    out["choices"] = {p.name: _choices(results, p.name) for p in phases}
    probes = aggregate_probes([seed_probes(r.trials) for r in results])
    if probes:
        out["probes"] = probes
    if routes:
        out["routes"] = aggregate_routes([r.trials for r in results], phases, routes)
    drives = aggregate_drives([r.trials for r in results], phases)
    if drives:
        out["drives"] = drives
    strategies = aggregate_strategies([seed_strategies(r.trials) for r in results])
    if strategies:
        out["strategies"] = strategies
    out["definitions"] = {
        "intervals": "ci95 is a 95% interval. A fraction of trials (training_last5_correct, "
                     "testing_first3_trained, testing_21_30_correct, testing_31_40_correct, "
                     "phase_correct_rate) is the pooled proportion of the seeds' trials "
                     "(mean; n seeds, trials pooled, values: each seed's fraction) with "
                     "Wilson's score interval on the effective sample size trials / "
                     "design_effect and the t(0.975, n - 1) quantile for z (Korn and "
                     "Graubard 1998); design_effect is the between-seed variance of the "
                     "pooled proportion over the variance of as many independent trials, at "
                     "least 1, and 1 when every trial agrees, so 20 agreeing seeds of 5 "
                     "trials give [0.958, 1], not [1, 1]. A 0/1 outcome per seed "
                     "(habituation_expected_nodes_rate, testing_food_before_criterion) and "
                     "each curve point (one trial per seed) take Wilson's interval over "
                     "seeds; habituation_wg_nodes_stats is a Student t interval of the mean",
        "habituation_expected_nodes_rate": "fraction of seeds whose world graph has the "
                                           "maze's expected_wg_nodes at the end of "
                                           "habituation (the paper's map: 7 for a T)",
        "training_last5_correct": "fraction of the last 5 training trials choosing the food arm",
        "testing_first3_trained": "fraction of the first 3 testing trials choosing the trained "
                                  "(training food) arm",
        "testing_21_30_correct": "fraction of testing trials 21-30 choosing the testing food arm",
        "testing_31_40_correct": "fraction of testing trials 31-40 choosing the testing food arm",
        "testing_food_before_criterion": "1 when the rat chose the testing food arm at least "
                                         "once before its criterion run (5 correct in a row) "
                                         "began, else 0 (all testing trials if it never did)",
        "testing_criterion": "median and quartiles over seeds of the testing trial from which "
                             "5 choices in a row are correct",
        "probes": "per phase with probe trials: each seed's probe arm angles (degrees "
                  "clockwise from the start heading: -90 the T's left arm, +90 its right; "
                  "null: no arm), the mean per probe number, the intermediate choices "
                  "(-45, 0, +45) between the last old-goal (-90) probe and the first "
                  "new-goal (+90) one, and Spearman's rho of angle against probe number",
        "strategies": "per phase whose probes are scored against its trained way (trials."
                      "jsonl strategy): per probe (phase_trial), the share of seeds that went "
                      "to the trained food's place (place), made the trained turn (response: "
                      "the arm at the trained arm's angle from the start heading), both (a "
                      "probe from the trained start) or neither (other), each with Wilson's "
                      "interval over seeds; by_seed: each seed's strategy [Packard & McGaugh "
                      "1996]",
        "testing_rise": "trials between the last testing trial on which at most 20% of seeds "
                        "chose the food arm and the first on which at least 80% did",
        "routes": ROUTES_DEFINITION,
        "choice": "the first arm entered (but the start's); a trial that enters no arm "
                  "counts as neither",
        "choices": "per phase: its trial numbers, which are probes, and each seed's choice "
                   "on each (in the order of seeds; null where the seed had no such trial)",
        "drives": "sessions with a drive set (Hirsh): per session, the pooled share of trials "
                  "choosing the arm of what the rat was deprived of (water when thirsty, "
                  "else food); per drive, the same over its last sessions",
    }
    return out
