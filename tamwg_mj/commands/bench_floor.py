"""``tamwg bench``'s floor, measured in slices between the run's trials (``sim/floor.py``).

After each trial the bench times a slice of the floor: the trial's simulated time of bare
``mj_step`` and one set of bare renders per decision. The slices' own time is kept out of the
run's wall time. The run over the floor is ``ratio_to_floor``; the same ratio over each quarter
of the trials (``ratio_by_quarter``) shows how much it moved while the bench ran.
"""

from __future__ import annotations

import sys
import time

from tamwg_mj.config.mazeset import MAIN
from tamwg_mj.config.run import RunConfig

QUARTERS = 4
SPREAD_WARN = 0.25     # the quarters' largest ratio over their smallest, minus 1


class FloorSlices:
    """The run's trials and the floor's slices beside them."""

    def __init__(self, cfg: RunConfig) -> None:
        from tamwg_mj.config.mazeset import maze_named, used_mazes
        from tamwg_mj.sim.floor import FloorMeter

        # A meter per maze of the run: a probe maze's trials are measured in its own walls.
        self.meters = {name: FloorMeter(maze_named(cfg, name), cfg.robot,
                                        render=cfg.perception.cameras)
                       for name in used_mazes(cfg)}
        self.cameras = cfg.perception.cameras
        self.spent_s = 0.0                         # the slices' wall time, not the run's
        self.parts: list[tuple[float, float]] = []  # (run s, floor s) per trial
        self._mark: float | None = None

    def start(self) -> None:
        """The run starts now."""
        self._mark = time.perf_counter()

    def run_clock(self) -> float:
        """``perf_counter`` less the slices' time so far: the run's own clock."""
        return time.perf_counter() - self.spent_s

    def trial(self, sim_time_s: float, decisions: int, maze: str = MAIN) -> None:
        """A trial in ``maze`` (a name of the run's mazes) ended now: time its slice."""
        t0 = time.perf_counter()
        run_s = t0 - (self._mark if self._mark is not None else t0)
        meter = self.meters[maze]
        physics, render = meter.measure(sim_time_s, decisions if self.cameras else 0)
        t1 = time.perf_counter()
        self.spent_s += t1 - t0
        self.parts.append((run_s, physics + render))
        self._mark = t1

    def close(self) -> None:
        for meter in self.meters.values():
            meter.close()

    def report(self, wall_s: float, stages: dict[str, float]) -> dict[str, object]:
        """The floor, the run's wall time (``wall_s``, slices excluded) over it, the physics
        and render stages each over their bare part, and the ratio per quarter of the trials;
        a line on stderr when the quarters differ by more than SPREAD_WARN."""
        meters = self.meters.values()
        physics_s = sum(m.physics_s for m in meters)
        render_s = sum(m.render_s for m in meters)
        floor_s = physics_s + render_s
        quarters = _quarters(self.parts)
        if len(quarters) > 1 and min(quarters) > 0 and \
                max(quarters) / min(quarters) - 1 > SPREAD_WARN:
            print(f"bench: the run's ratio to its floor moved from {min(quarters):.2f} to "
                  f"{max(quarters):.2f} between quarters of its trials (the machine's load "
                  "changed): run it again for figures to compare", file=sys.stderr, flush=True)

        def over(stage: float, bare: float) -> float | None:
            return round(stage / bare, 3) if bare else None

        # Four decimals: a short run's bare renders take a few ms, and three would blur the
        # ratios a reader recomputes from the printed seconds.
        return {"physics_s": round(physics_s, 4), "render_s": round(render_s, 4),
                "floor_s": round(floor_s, 4), "physics_steps": sum(m.steps for m in meters),
                "render_sets": sum(m.render_sets for m in meters), "slices": len(self.parts),
                "ratio_to_floor": over(wall_s, floor_s),
                "ratio_by_quarter": [round(q, 3) for q in quarters],
                "physics_stage_over_bare": over(stages.get("physics", 0.0), physics_s),
                "render_stage_over_bare": over(stages.get("render", 0.0), render_s)}


def _quarters(parts: list[tuple[float, float]]) -> list[float]:
    """Run over floor in each of QUARTERS consecutive groups of the trials (fewer groups
    when there are fewer trials); a group with no floor is left out."""
    n = len(parts)
    groups = min(QUARTERS, n)
    out = []
    for g in range(groups):
        chunk = parts[g * n // groups:(g + 1) * n // groups]
        run_s, floor_s = sum(p[0] for p in chunk), sum(p[1] for p in chunk)
        if floor_s > 0:
            out.append(run_s / floor_s)
    return out
