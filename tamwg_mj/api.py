"""The public API: configs, mazes, worlds, the model, one decision at a time or a whole run.

Everything ``tamwg run`` does goes through these names (the CLI is built on them)::

    import tamwg_mj as tm
    cfg = tm.load_config(settings={"world": "kinematic", "seed": 3})
    session = tm.Session(cfg)                 # the rat, the worlds, the protocol
    step = session.step()                     # sense -> decide -> act, one decision
    step.activity.PlaceCellL                  # every module by its paper name
    record = session.run_trial()              # the rest of this trial
    summary = tm.run_protocol(cfg, "runs/x")  # the whole protocol into a run folder

A Session keeps one rat over the protocol's trials and mazes, in memory (no run folder);
``run_protocol`` writes the run folder ``tamwg run`` writes (trials, checkpoints, summary).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping

from tamwg_mj.config.loader import read_toml
from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.config.mazeset import MAIN, maze_named
from tamwg_mj.config.run import RunConfig, run_config_from
from tamwg_mj.errors import TrialStopped, UserError
from tamwg_mj.maze import Maze
from tamwg_mj.model.activity import Activity
from tamwg_mj.model.agent import Decision, FoodSignal, TamWgAgent
from tamwg_mj.runner.episode import TrialEpisode
from tamwg_mj.runner.experiment import MazeWorlds, build_agent, make_world, run_experiment
from tamwg_mj.runner.protocol import NextTrial, Protocol
from tamwg_mj.runner.trial import StepHook, TrialRecord, trial_record
from tamwg_mj.worlds.base import Sensed, TrialWorld

__all__ = ["Activity", "Decision", "Hooks", "Maze", "MazeConfig", "RunConfig", "Sensed",
           "Session", "Step", "TamWgAgent", "TrialRecord", "TrialWorld", "config_from_toml",
           "load_config", "make_agent", "make_world", "maze_of", "run_protocol"]


def load_config(path: str | Path | None = None, *,
                settings: Mapping[str, Any] | None = None) -> RunConfig:
    """A run config: the file at ``path`` (None: the defaults, configs/default.toml), with
    ``settings`` as dotted keys set as if the file held them (``{"model.lesion": "wg",
    "world": "kinematic"}``), checked like the file. Bad keys or values raise UserError."""
    return run_config_from(read_toml(path) if path is not None else {}, None, settings)


def config_from_toml(text: str, *, settings: Mapping[str, Any] | None = None) -> RunConfig:
    """A run config from TOML text (a maze written down in a notebook, for example)."""
    import tomllib
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"the config text is not TOML ({exc}): fix the text") from None
    return run_config_from(data, None, settings)


def maze_of(cfg: RunConfig, name: str = MAIN) -> Maze:
    """The maze's layout (places, arms, walls in metres) of ``[maze]`` or ``[mazes.NAME]``."""
    return maze_named(cfg, name).layout_maze


def make_agent(cfg: RunConfig) -> TamWgAgent:
    """The TAM-WG model of ``cfg``: its 17 modules are attributes by their paper names."""
    return build_agent(cfg)


@dataclass(frozen=True)
class Hooks:
    """Calls a run makes: after every decision, after every trial, as a phase starts."""

    on_step: StepHook | None = None                     # (sensed, decision, agent)
    on_trial: Callable[[TrialRecord], None] | None = None
    on_phase: Callable[[str], None] | None = None


def run_protocol(cfg: RunConfig, out_dir: str | Path, *, hooks: Hooks = Hooks(),
                 resume: bool = False, force: bool = False, **kwargs: Any) -> dict:
    """Run the whole protocol into the run folder ``out_dir`` (what ``tamwg run`` writes:
    config.toml, trials.jsonl, checkpoints, summary.json) and return the summary.
    ``resume`` continues a killed run; ``force`` clears an earlier run's files."""
    return run_experiment(cfg, Path(out_dir), on_trial=hooks.on_trial, on_step=hooks.on_step,
                          on_phase=hooks.on_phase, resume=resume, force=force, **kwargs)


@dataclass(frozen=True)
class Step:
    """One decision: what the rat sensed, what it decided, every module's activity, and
    whether the trial ended at it (then ``record`` is the trial's)."""

    sensed: Sensed
    decision: Decision
    trial_over: bool
    record: TrialRecord | None = None

    @property
    def activity(self) -> Activity:
        return self.decision.activity


class Session:
    """One rat in the worlds of ``cfg``, walking its protocol a decision at a time.

    ``step()`` starts the protocol's next trial when none is running. The session owns its
    worlds: ``close()`` them (or use ``with``)."""

    def __init__(self, cfg: RunConfig, agent: TamWgAgent | None = None) -> None:
        self.cfg = cfg
        self.agent = make_agent(cfg) if agent is None else agent
        self.protocol = Protocol(cfg)
        self.worlds = MazeWorlds(cfg)
        self.records: list[TrialRecord] = []
        self._episode: TrialEpisode | None = None
        self._next: NextTrial | None = None
        self._sensed: Sensed | None = None

    @property
    def finished(self) -> bool:
        """Every trial of the protocol has run."""
        return self.protocol.finished and self._episode is None

    @property
    def trial(self) -> NextTrial | None:
        """The running trial's phase, numbers and plan (None between trials)."""
        return self._next if self._episode is not None else None

    def start_trial(self) -> NextTrial:
        """Start the protocol's next trial (the one ``tamwg run`` would run next)."""
        if self._episode is not None:
            raise UserError("a trial is running: finish it (run_trial) before starting another")
        if self.protocol.finished:
            raise UserError("the protocol is finished: make a new Session to run it again")
        nxt = self.protocol.next_trial()
        plan = nxt.plan
        ep = TrialEpisode(self.worlds.get(plan), plan.maze, nxt.phase, self.cfg.trial,
                          trial=nxt.trial, start=plan.start, probe=plan.probe,
                          maze_name=plan.maze_name, trained=plan.trained)
        self.agent.reset_trial(ep.start_xy, ep.drive_levels, probe=ep.probe)
        self._episode, self._next = ep, nxt
        try:
            self._sensed = ep.begin()
        except TrialStopped as stop:
            ep.stopped(stop)
        return nxt

    def step(self) -> Step:
        """One decision of the running trial (a new one is started when none runs)."""
        if self._episode is None:
            self.start_trial()
        ep, sensed = self._episode, self._sensed
        assert ep is not None and sensed is not None
        decision = self.agent.step(sensed.percept, sensed.odometry,
                                   FoodSignal(eaten=sensed.food_eaten,
                                              drank=sensed.water_drunk))
        over = ep.over or ep.conclude(look_again=decision.look_again)
        if not over:
            try:
                self._sensed = ep.act(decision)
            except TrialStopped as stop:
                ep.stopped(stop)
                over = True
        record = self._finish() if over else None
        return Step(sensed, decision, over, record)

    def _finish(self) -> TrialRecord:
        ep, nxt = self._episode, self._next
        assert ep is not None and nxt is not None
        rec = trial_record(ep, self.agent, nxt.phase_trial)
        self.protocol.done(rec, self.agent.WorldGraphL.n_nodes)
        self.records.append(rec)
        self._episode, self._sensed = None, None
        return rec

    def run_trial(self, on_step: Callable[[Step], None] | None = None) -> TrialRecord:
        """Run the running trial (or the next one) to its end; returns its record."""
        while True:
            step = self.step()
            if on_step is not None:
                on_step(step)
            if step.record is not None:
                return step.record

    def run(self, on_step: Callable[[Step], None] | None = None,
            on_trial: Callable[[TrialRecord], None] | None = None,
            phases: int | None = None) -> list[TrialRecord]:
        """Run the rest of the protocol (or its next ``phases`` phases) in memory."""
        stop_at = None if phases is None else self.protocol.state.phase_index + phases
        while not self.protocol.finished and (stop_at is None or
                                              self.protocol.state.phase_index < stop_at):
            rec = self.run_trial(on_step)
            if on_trial is not None:
                on_trial(rec)
        return list(self.records)

    def close(self) -> None:
        self.worlds.close()

    def __enter__(self) -> Session:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
