"""The agent's step on hand-made percepts (no world): Rat's reading of a percept [P 3.1], the
reinforcement [P 3.5, 3.15] and the look the rat repeats (docs/model.md, "Reinforcement",
"Affordance evidence"): no module steps on an inconclusive look.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from perception.percept import FoodSighting, LandmarkSighting, Percept
from tamwg_mj.model.agent import FoodSignal, TamWgAgent
from tamwg_mj.model.params import ModelParams
from tamwg_mj.model.rat import Rat

BOUNDS = (-1.75, 1.75, 0.0, 2.5)
CORRIDOR = Percept(openings_deg=(0.0, 180.0), opening_clearance_m=(2.0, 0.3))
NORTH = (0.0, 0.25, 90.0)


def _agent(seed: int = 0) -> TamWgAgent:
    agent = TamWgAgent(ModelParams(), ("red", "blue"), BOUNDS, seed)
    agent.reset_trial(NORTH[:2])
    return agent


# --- Rat --------------------------------------------------------------------------------------
def test_rat_reads_snapped_turns_the_movement_and_the_sightings() -> None:
    rat = Rat()
    p = Percept(landmarks=(LandmarkSighting("red", 30.0, 2.0),),
                food=FoodSighting(-20.0, 1.5), openings_deg=(3.0, -4.0, 91.0, 178.0),
                opening_clearance_m=(1.0, 1.5))
    s = rat.peek(p, (0.2, 0.3, 91.0))
    # 3 and -4 are one turn, with the larger clearance; clearances not given are unknown (inf).
    assert s.turns == (0, 90, 180) and s.clearances == {0: 1.5, 90: math.inf, 180: math.inf}
    assert (s.heading_index, s.heading_deg, s.moved) == (2, 91.0, (0.0, 0.0))
    assert s.landmarks == {"red": (30.0, 2.0)}
    assert (s.food_bearing, s.food_distance) == (-20.0, 1.5)
    rat.peek(p, (1.0, 1.0, 0.0))                       # a look not taken: no reference point
    assert rat.peek(p, (1.0, 1.0, 0.0)).moved == (0.0, 0.0)
    rat.take(s)
    assert rat.peek(p, (0.5, 0.1, 0.0)).moved == pytest.approx((0.3, -0.2))
    rat.reset_trial()
    assert rat.peek(p, (0.5, 0.1, 0.0)).moved == (0.0, 0.0)


def test_rat_keeps_the_stretches_of_the_clearer_of_two_merged_openings() -> None:
    a, b = ("a",), ("b",)
    p = Percept(openings_deg=(2.0, -2.0), opening_clearance_m=(0.5, 0.9), ahead=(a, b))
    assert Rat().peek(p, (0.0, 0.0, 90.0)).ahead == {0: b}
    p = Percept(openings_deg=(2.0, -2.0), opening_clearance_m=(0.9, 0.5), ahead=(a,))
    assert Rat().peek(p, (0.0, 0.0, 90.0)).ahead == {0: a}      # missing stretches: ()


# --- Reinforcement --------------------------------------------------------------------------
def test_reinforcement_is_hunger_scaled_when_food_is_perceived_else_the_penalty() -> None:
    agent = _agent()
    assert agent.reinforcement(True, False, 0.0, 0.5) == pytest.approx(1.0 * 0.5)
    assert agent.reinforcement(False, True, 0.12, 0.6) == pytest.approx(0.6 + 0.12)
    assert agent.reinforcement(False, False, 0.12, 0.6) == pytest.approx(-0.05)


def test_a_step_seeing_food_is_rewarded_and_steps_the_drive() -> None:
    agent = _agent()
    p = Percept(food=FoodSighting(0.0, 1.0), openings_deg=(0.0, 180.0),
                opening_clearance_m=(2.0, 0.3))
    d = agent.step(p, NORTH)
    phv = 0.6
    assert d.diagnostics["reinforcement"] == pytest.approx(phv)          # 1 x phv / mhv
    assert d.diagnostics["drive"] == pytest.approx(phv + 0.003 * 0.4 + 0.15 * 0.4)
    assert d.diagnostics["ST"].max() == pytest.approx(0.6 * phv)
    h1 = agent.Drive.hunger
    d = agent.step(CORRIDOR, (0.0, 0.75, 90.0), FoodSignal(eaten=True))
    assert d.diagnostics["reward"] == pytest.approx(0.2 * h1)            # rv = (phv / mhv) r
    assert d.diagnostics["reinforcement"] == pytest.approx(h1 + 0.2 * h1)


# --- A decision --------------------------------------------------------------------------------
def test_a_corridor_step_goes_on_and_counts_the_step() -> None:
    agent = _agent()
    d = agent.step(CORRIDOR, NORTH)
    assert (d.turn_deg, d.heading_deg, d.displacement_m, d.look_again) == (0.0, 90.0, 0.5, False)
    assert agent.trial_step == 1 and d.diagnostics["turns"] == (0, 180)
    assert d.diagnostics["aPS"][40] == 1.0 and d.diagnostics["AF"][4] == 0.0
    assert d.activity.look_again is False
    # The DynamicRL bump follows the odometry from the second step on.
    before = agent.DynamicRL.anchor.copy()
    agent.step(CORRIDOR, (0.0, 0.75, 90.0))
    assert agent.DynamicRL.anchor - before == pytest.approx([0.5 / agent.DynamicRL.scale, 0.0])


def test_a_look_that_sees_nothing_is_looked_again_and_nothing_steps() -> None:
    agent = _agent()
    agent.step(CORRIDOR, NORTH)
    hunger, steps, node = agent.Drive.hunger, agent.trial_step, agent.WorldGraphL.current
    weights = agent.PlaceCellL.w.copy()
    d = agent.step(Percept(), (0.0, 0.75, 93.0))
    assert d.look_again and (d.turn_deg, d.heading_deg, d.displacement_m) == (0.0, 90.0, 0.0)
    assert agent.Drive.hunger == hunger and agent.trial_step == steps
    assert np.array_equal(agent.PlaceCellL.w, weights)
    diag = d.diagnostics
    assert diag["wg_node"] == node and diag["aff_changed"] is False and diag["turns"] == ()
    assert diag["believed_turns"] == (180,)         # the way it came, expected after a move
    assert diag["heading_index"] == 2
    assert diag["drive"] == hunger and diag["reinforcement"] == 0.0 and not diag["I"].any()
    assert not diag["aPS"].any() and not diag["wg_expectations"].any()
    assert diag["food_seen"] is False and diag["delta_tam"] == diag["delta_wg"] == 0.0
    assert d.activity.look_again is True


def test_nothing_afforded_while_eating_turns_to_look_round() -> None:
    agent = _agent()
    d = agent.step(Percept(), NORTH, FoodSignal(eaten=True))
    assert (d.turn_deg, d.heading_deg, d.displacement_m) == (90.0, 180.0, 0.0)
    assert not d.look_again and agent.trial_step == 1
