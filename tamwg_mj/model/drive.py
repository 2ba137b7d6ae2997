"""Drive: the rat's hunger and the reward it gets from food [paper 3.2].

    hv = ((phv + alpha * d) - r * phv) + i * d,   d = mhv - phv
    rv = (phv / mhv) * r

r is the reduction constant, registered only on the step the rat eats; i is the incentive
constant, registered only when the rat perceives food (and does not eat) [reference 7].
"""

from __future__ import annotations

from dataclasses import dataclass

from tamwg_mj.model.params import DriveParams


@dataclass(frozen=True)
class DriveOutput:
    hunger: float      # hv after the update
    previous: float    # phv
    reward: float      # rv


class Drive:
    """The hunger drive."""

    def __init__(self, params: DriveParams) -> None:
        self.p = params
        self.hunger = params.initial

    def step(self, *, ate: bool, food_seen: bool) -> DriveOutput:
        p = self.p
        phv = self.hunger
        d = p.max_hunger - phv
        r = p.reduction if ate else 0.0
        i = p.incentive if (food_seen and not ate) else 0.0
        hv = ((phv + p.alpha * d) - r * phv) + i * d
        self.hunger = min(max(hv, 0.0), p.max_hunger)
        return DriveOutput(hunger=self.hunger, previous=phv, reward=(phv / p.max_hunger) * r)

    @property
    def level(self) -> float:
        """Hunger as a fraction of its maximum, phv / mhv."""
        return self.hunger / self.p.max_hunger
