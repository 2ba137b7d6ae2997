"""TamWgAgent: the 17 modules of TAM-WG wired into one step [paper Fig. 5, Fig. 6].

One ``step`` is one model iteration: Rat reads the percept and odometry; Drive updates; the
perceptual schemas feed their feature detector layers; AffordancesSL recognises the affordance
state and learns; PlaceCellL feeds WorldGraphL, which recognises the place and learns;
MotivationalS sums I; ActionSelectionS picks the winner. The order follows paper 3.5 and 3.15.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from perception.compass import absolute_direction, direction_to_heading, heading_index as snapped_index
from perception.percept import Percept
from tamwg_mj.model.activity import Activity
from tamwg_mj.model.affordance_evidence import AffordanceEvidence
from tamwg_mj.model.affordances_sl import AffordancesSL
from tamwg_mj.model.drive import Drive
from tamwg_mj.model.fdl import FdlKernel, FeatureDetectorLayer, InputPCL
from tamwg_mj.model.motivation import ActionSelectionS, MotivationalS
from tamwg_mj.model.params import N_CELLS, ModelParams
from tamwg_mj.model.rat import Rat
from tamwg_mj.model.state_io import check_compatible, read_saved, restore_agent, save_agent
from tamwg_mj.model.schemas import AffordancesPS, DynamicRL, LandmarksPS, WallsPS
from tamwg_mj.model.world_graph import WorldGraphL


@dataclass(frozen=True)
class FoodSignal:
    """What the world says about food at this step (perceived food comes in the Percept)."""

    eaten: bool = False
    drank: bool = False     # the rat drank water at this step (a rat with a thirst drive)


@dataclass(frozen=True)
class Decision:
    """ActionSelectionS's output and every module's activity at this step."""

    turn_deg: float
    heading_deg: float
    displacement_m: float
    diagnostics: dict[str, object] = field(default_factory=dict)
    look_again: bool = False    # an inconclusive look: no module stepped, the rat looks again

    @property
    def activity(self) -> Activity:
        """Every module's activity at this step, by paper name (typed)."""
        return Activity.from_diagnostics(self.diagnostics, self.look_again)


class TamWgAgent:
    """The TAM-WG model."""

    def __init__(self, params: ModelParams, landmark_names: tuple[str, ...],
                 bounds: tuple[float, float, float, float], seed: int, *,
                 fdl_kernel: FdlKernel | None = None) -> None:
        """``landmark_names``: the landmarks the rat can tell apart (one LandmarksPS slot
        each); ``bounds`` (xmin, xmax, ymin, ymax, m): the extent its DynamicRL covers;
        ``fdl_kernel``: a compiled step for the feature detector layers (tamwg_mj.accel),
        None runs the numpy reference code. The model sees no maze, only percepts."""
        self.params = params
        self.landmark_names = tuple(landmark_names)
        self.start_xy = ((bounds[0] + bounds[1]) / 2, (bounds[2] + bounds[3]) / 2)
        seeds = np.random.SeedSequence(seed).spawn(2)
        init_rng = np.random.default_rng(seeds[0])
        self.rng = np.random.default_rng(seeds[1])       # the model's noise at run time
        f, s = params.fdl, params.schema
        n_lm = len(self.landmark_names)

        def fdl(name: str, n_in: int) -> FeatureDetectorLayer:
            return FeatureDetectorLayer(name, n_in, f, init_rng, fdl_kernel)

        # --- the 17 modules, by their paper names ---------------------------------------------
        self.Rat = Rat()
        self.Drive = Drive(params.drive)
        # Thirst: the second drive of Guazzelli's MotivationalS, present when listed.
        self.Thirst = Drive(params.thirst) if params.has_thirst else None
        # Our addition, not a paper module: the openings believed over looks (docs/model.md).
        self.AffordanceEvidence = AffordanceEvidence(s)
        self.AffordancesPS = AffordancesPS(s)
        self.AffordancesFDL = fdl("AffordancesFDL", N_CELLS)
        self.AffordancesSL = AffordancesSL(params.tam, f.units)
        self.WallsPS = WallsPS()
        self.WallsFDL = fdl("WallsFDL", N_CELLS)
        self.DynamicRL = DynamicRL(s, bounds)
        self.PathIntFDL = fdl("PathIntFDL", s.drl_size ** 2)
        self.LandmarksPS = LandmarksPS(s, self.landmark_names)
        self.LandmarksFDL = [fdl(f"LandmarksFDL{k + 1}", 2 * N_CELLS) for k in range(n_lm)]
        self.LandmarksL = fdl("LandmarksL", n_lm * f.units)
        self.InputPCL = InputPCL(s.ipcl_gains)
        self.PlaceCellL = fdl("PlaceCellL", 3 * f.units)
        self.WorldGraphL = WorldGraphL(params.wg, f.units,
                                       ("thirst",) if params.has_thirst else ())
        self.MotivationalS = MotivationalS(params.action, params.tam, params.wg,
                                           s.affordance_sigma, self.rng, params.lesion,
                                           params.probe_lesion)
        self.ActionSelectionS = ActionSelectionS(params.action)
        self.trial_step = 0

    @property
    def layers(self) -> list[FeatureDetectorLayer]:
        return [self.AffordancesFDL, self.WallsFDL, self.PathIntFDL, *self.LandmarksFDL,
                self.LandmarksL, self.PlaceCellL]

    def save(self, folder: str | Path) -> None:
        """Save the learned state as ``folder/model.npz`` + ``folder/model.json``."""
        save_agent(self, folder)

    def load(self, folder: str | Path) -> None:
        """Load a state saved by ``save``; it must come from the same parameters and maze."""
        arrays, meta = read_saved(folder)
        check_compatible(self, meta, folder)
        restore_agent(self, arrays, meta)

    def reset_trial(self, start_xy: tuple[float, float],
                    drives: dict[str, float] | None = None, probe: bool = False) -> None:
        """A new trial: the experimenter puts the rat at ``start_xy`` (m), which anchors its
        DynamicRL; ``drives`` (fraction of each drive's maximum, e.g. {"hunger": 0.9,
        "thirst": 0.1}) are the levels deprivation left it with (None: as they are).
        ``probe``: a probe trial, on which ``probe_lesion`` cuts (the model itself is not
        told: nothing else differs)."""
        for name, level in (drives or {}).items():
            drive = self.Drive if name == "hunger" else self.Thirst
            if drive is None:
                raise ValueError(f"the rat has no {name} drive: add it to model.drives")
            drive.hunger = float(level) * drive.p.max_hunger
        self.start_xy = (float(start_xy[0]), float(start_xy[1]))
        self.MotivationalS.on_probe = bool(probe)
        self.Rat.reset_trial()
        self.AffordanceEvidence.reset_trial()
        self.DynamicRL.reset(self.start_xy)
        self.AffordancesSL.reset_trial()
        self.WorldGraphL.reset_trial()
        self.trial_step = 0

    def _look_again(self, odometry: tuple[float, float, float],
                    believed: tuple[int, ...]) -> Decision:
        """The look missed an opening the rat expected, or saw none at all (sensor faults):
        no module steps on it; the rat looks again, facing as it does (docs/model.md,
        "Affordance evidence")."""
        heading = snapped_index(float(odometry[2]))
        zeros = np.zeros(N_CELLS)
        diagnostics: dict[str, object] = {
            "aPS": zeros, "RE_TAM": zeros, "RE_WG": zeros, "I": zeros,
            "drive": self.Drive.hunger, "thirst": self._thirst_level(), "reward": 0.0,
            "reinforcement": 0.0, "delta_tam": 0.0,
            "delta_wg": 0.0, "wg_expectations": np.zeros(8), "wg_node": self.WorldGraphL.current,
            "aff_state": self.AffordancesSL.current, "aff_changed": False,
            "heading_index": heading, "turns": (), "believed_turns": believed,
            "food_seen": False, "water_seen": False,
        }
        return Decision(0.0, direction_to_heading(heading), 0.0, diagnostics, look_again=True)

    def _thirst_level(self) -> float:
        return 0.0 if self.Thirst is None else self.Thirst.hunger

    def reinforcement(self, food_seen: bool, ate: bool, reward: float, level: float) -> float:
        """Positive when the last movement let the rat perceive (or eat) food, else negative."""
        tam = self.params.tam
        if food_seen or ate:
            return tam.food_seen_reward * level + reward
        return -tam.no_food_penalty

    def step(self, percept: Percept, odometry: tuple[float, float, float],
             food: FoodSignal = FoodSignal()) -> Decision:
        look = self.Rat.peek(percept, odometry)
        believed, act = self.AffordanceEvidence(look)
        if not act and not food.eaten and not food.drank:
            return self._look_again(odometry, believed)
        rat = self.Rat.take(look)
        food_seen = rat.food_bearing is not None
        drive = self.Drive.step(ate=food.eaten, food_seen=food_seen)
        level = drive.previous / self.params.drive.max_hunger
        r = r_hunger = self.reinforcement(food_seen, food.eaten, drive.reward, level)
        more: dict[str, float] = {}
        thirst_level, water_seen = 0.0, rat.water_bearing is not None
        if self.Thirst is not None:
            thirst = self.Thirst.step(ate=food.drank, food_seen=water_seen)
            thirst_level = thirst.previous / self.params.thirst.max_hunger
            more["thirst"] = self.reinforcement(water_seen, food.drank, thirst.reward,
                                                thirst_level)
            # TAM has no drive input: it learns from whichever resource the move found.
            if max(r_hunger, more["thirst"]) > 0:
                r = max(r_hunger, 0.0) + max(more["thirst"], 0.0)
        # TAM: affordances (as believed over looks) -> state -> actor-critic.
        aps = self.AffordancesPS(believed)
        afdl = self.AffordancesFDL(aps)
        aff_state, changed = self.AffordancesSL.recognise(afdl, believed)
        delta_tam = self.AffordancesSL.reinforce(r)
        # WG: walls, path integration and landmarks -> place cells -> world graph.
        wps = self.WallsPS(aps)
        wfdl = self.WallsFDL(wps)
        if self.trial_step > 0:
            self.DynamicRL.move(*rat.moved)
        pips = self.DynamicRL()
        pifdl = self.PathIntFDL(pips)
        lps = self.LandmarksPS(rat.landmarks)
        lfdls = np.array([layer(lps[k]) for k, layer in enumerate(self.LandmarksFDL)])
        lfdl = self.LandmarksL(lfdls.ravel())          # (the layers' outputs, concatenated)
        ipcl = self.InputPCL(wfdl, pifdl, lfdl)
        pcl = self.PlaceCellL(ipcl)
        delta_wg = self.WorldGraphL.reinforce(r_hunger, pcl, more)
        # A turn where the rat stands shows the same place from another side: its affordance
        # pattern (egocentric) changes, but that is no new place (docs/model.md).
        turned_in_place = self.trial_step > 0 and \
            math.hypot(*rat.moved) < self.params.wg.in_place_m
        # With planning, the graph drops the arcs the rat cannot take from here now.
        afforded = frozenset(absolute_direction(rat.heading_index, t) for t in rat.turns) \
            if self.params.wg.planning else None
        node = self.WorldGraphL.update(pcl, rat.heading_index, changed and not turned_in_place,
                                       (rat.x, rat.y), afforded)
        # Each drive's expectation counts by its level against the strongest drive's.
        weights = None
        if self.Thirst is not None:
            top = max(level, thirst_level, 1e-9)
            weights = {"hunger": level / top, "thirst": thirst_level / top}
        ex = self.WorldGraphL.expectations(pcl, weights)
        # Motivation and action selection.
        fields = self.MotivationalS(list(rat.turns), rat.heading_index,
                                    self.AffordancesSL.weights(), ex, rat.food_bearing, level,
                                    rat.water_bearing, thirst_level)
        if rat.turns:
            action = self.ActionSelectionS(fields, list(rat.turns), rat.clearances,
                                           rat.heading_index, rat.ahead)
            turn, direction, disp = action.turn_deg, action.direction, action.displacement_m
        else:
            # Nothing afforded as the rat eats (a failed look is skipped above): look round.
            turn, direction, disp = 90, (rat.heading_index + 2) % 8, 0.0
        self.AffordanceEvidence.expect(rat, turn, direction, disp)
        self.AffordancesSL.mark(direction)
        self.WorldGraphL.mark(direction, pcl)
        self.trial_step += 1
        diagnostics: dict[str, object] = {
            "aPS": aps, "wPS": wps, "lPS": lps, "piPS": pips, "aFDL": afdl, "wFDL": wfdl,
            "piFDL": pifdl, "lFDL": lfdls, "lL": lfdl, "iPCL": ipcl, "pcl": pcl,
            "AF": fields.af, "ST": fields.st, "RE_TAM": fields.re_tam, "RE_WG": fields.re_wg,
            "I": fields.total, "wg_expectations": ex, "wg_node": node,
            "aff_state": aff_state, "aff_changed": changed, "drive": drive.hunger,
            "thirst": self._thirst_level(), "water_seen": water_seen,
            "reinforcement": r, "reward": drive.reward, "delta_tam": delta_tam,
            "delta_wg": delta_wg, "heading_index": rat.heading_index, "turns": rat.turns,
            "believed_turns": believed,
            "affordance_evidence": self.AffordanceEvidence.evidence.copy(),
            "wg_similarities": tuple(self.WorldGraphL.last_similarities),
            "food_seen": food_seen,
        }
        return Decision(float(turn), direction_to_heading(direction), float(disp), diagnostics)
