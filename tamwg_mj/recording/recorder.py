"""``Recorder``: logs a run to a rerun ``.rrd`` file through the runner's hooks.

Per decision (``step``; buffered and sent as columns in blocks, see ``columns``): camera
images as JPEG, the true trajectory and pose, the rat's odometric pose, the affordance schema
and the motivation fields as 80-cell bar charts, drive, reward, reinforcement, TD errors and
the WG expectations as series, and the world graph when its structure or current node changed. Per trial and phase (``trial``, ``phase``): a text log.
Timelines: ``decision`` (sequence over the run) and ``sim_time`` (seconds).
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import rerun as rr

from tamwg_mj.config.run import PhaseConfig, RunConfig
from tamwg_mj.errors import UserError
from tamwg_mj.files import check_target
from tamwg_mj.model.agent import Decision, TamWgAgent
from perception.compass import direction_to_heading
from tamwg_mj.model.params import N_DIRECTIONS
from tamwg_mj.recording import paths as P
from tamwg_mj.recording import scene
from tamwg_mj.recording.columns import TrialBuffer
from tamwg_mj.recording.layout import CAMERA_ORDER, blueprint
from tamwg_mj.runner.trial import TrialRecord, is_correct
from tamwg_mj.worlds.base import Sensed

JPEG_QUALITY = 80      # small files; the images are for looking at, not for measuring
# Each send_columns costs ~0.25 ms per entity whatever its length: send in blocks.
FLUSH_ROWS = 64


def _check_path(path: Path, force: bool = False) -> None:
    """Fail before the run starts, in one line, when the recording cannot be written (or
    would overwrite a file that is not a recording, without ``force``)."""
    if path.suffix != ".rrd":
        raise UserError(f"recording '{path}' must end in .rrd (the viewer picks its loader "
                        "by extension): give e.g. --record run.rrd")
    check_target(path, "rrd", force, what="recording")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("ab"):
            pass
    except OSError as exc:
        raise UserError(f"cannot write recording '{path}' ({exc.strerror}): give a writable "
                        "--record path") from None


def encode_jpeg(rgb: np.ndarray) -> bytes:
    """An HxWx3 uint8 RGB image as JPEG bytes."""
    ok, buf = cv2.imencode(".jpg", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR),
                           [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY])
    if not ok:
        raise ValueError(f"JPEG encoding failed for an image of shape {rgb.shape}")
    return buf.tobytes()


class Recorder:
    """Writes one run to ``path``; pass ``step``, ``trial`` and ``phase`` to the runner."""

    def __init__(self, cfg: RunConfig, path: Path, *, force: bool = False) -> None:
        self.cfg = cfg
        self.path = Path(path)
        _check_path(self.path, force)
        self.rec = rr.RecordingStream("tamwg-mj")
        # Wall-clock timelines would make two recordings of one seed differ for no use.
        self.rec.set_log_time_enabled(False)
        self.rec.set_log_tick_enabled(False)
        cameras = CAMERA_ORDER if cfg.world == "physics" else ()
        try:
            self.rec.save(self.path, default_blueprint=blueprint(cameras))
        except RuntimeError as exc:
            raise UserError(f"cannot write recording '{self.path}' ({exc}): give a writable "
                            "--record path") from None
        self.rec.send_recording_name(f"tamwg {cfg.world} seed {cfg.seed}")
        self.decision = 0
        self._sim_last = 0.0
        self._sim_offset = 0.0
        self._phase: PhaseConfig | None = None
        self._path: list[tuple[float, float]] = []
        self._past: list[list[tuple[float, float]]] = []
        self._food_xy: tuple[float, float] | None = None
        self._graph_key: scene.GraphKey | None = None
        self._buf = TrialBuffer()
        self._closed = False
        self._log_static()

    # --- static -------------------------------------------------------------------------
    def _log_static(self) -> None:
        maze = self.cfg.maze
        self.rec.log(P.WALLS, scene.walls(maze), static=True)
        self.rec.log(P.POSTS, scene.posts(maze), static=True)
        for entity, style in scene.styles().items():
            self.rec.log(entity, style, static=True)
        self.rec.log(P.SIGNALS, rr.SeriesLines(names=list(P.SIGNAL_KEYS)), static=True)
        self.rec.log(P.EXPECTATIONS, rr.SeriesLines(
            names=[f"{direction_to_heading(d):.0f} deg" for d in range(N_DIRECTIONS)]),
            static=True)
        protocol = ", ".join(f"{p.name} {p.trials} (food {p.food})" for p in self.cfg.phase)
        self.rec.set_time(P.DECISION_TIMELINE, sequence=0)
        self.rec.set_time(P.SIM_TIMELINE, duration=0.0)
        self.rec.log(P.EVENTS, rr.TextLog(
            f"run: world {self.cfg.world}, seed {self.cfg.seed}; protocol: {protocol}",
            level="INFO"))

    # --- hooks --------------------------------------------------------------------------
    def phase(self, name: str) -> None:
        self._now()
        self._phase = next((p for p in self.cfg.phase if p.name == name), None)
        food = self._phase.food if self._phase else "?"
        self.rec.log(P.EVENTS, rr.TextLog(f"phase {name} starts (food {food})", level="INFO"))
        self._past = []
        self.rec.log(P.PAST_PATHS, rr.Clear(recursive=False))

    def step(self, sensed: Sensed, decision: Decision, agent: TamWgAgent) -> None:
        """Buffer this decision's rows; they go out as columns every FLUSH_ROWS decisions."""
        self.decision += 1
        if agent.trial_step == 1:       # the agent's first step of a trial
            self._path = []
        buf, row = self._buf, len(self._buf)
        buf.seq.append(self.decision)
        buf.sim.append(self._sim_time(sensed.sim_time_s))
        for name, img in (sensed.images or {}).items():
            buf.images[name].append((row, encode_jpeg(img)))
        x, y, _ = sensed.true_pose
        self._path.append((float(x), float(y)))
        buf.paths.append(scene.flip(self._path))
        buf.poses[P.ROBOT].append(scene.pose_vectors(sensed.true_pose))
        buf.poses[P.ODOMETRY].append(scene.pose_vectors(sensed.odometry))
        d = decision.diagnostics
        for key in P.BAR_KEYS:
            buf.bars[key].append(np.asarray(d[key], dtype=np.float32))
        buf.scalars[P.SIGNALS].append(np.array([d[k] for k in P.SIGNAL_KEYS], dtype=float))
        buf.scalars[P.EXPECTATIONS].append(np.asarray(d["wg_expectations"], dtype=float))
        key = scene.graph_key(agent.WorldGraphL)
        if key != self._graph_key:      # nodes move every step; re-log only on a real change
            self._graph_key = key
            buf.graphs.append((row, scene.graph_row(agent.WorldGraphL)))
        food = tuple(sensed.food_xy) if sensed.food_xy is not None else None
        if food != self._food_xy or sensed.food_eaten:
            self._now()
            if food != self._food_xy:
                self._food_xy = food    # type: ignore[assignment]
                self.rec.log(P.FOOD, rr.Clear(recursive=False) if food is None
                             else scene.food(self.cfg.maze, food))  # type: ignore[arg-type]
            if sensed.food_eaten:
                self.rec.log(P.EVENTS, rr.TextLog("food eaten", level="INFO"))
        if len(buf) >= FLUSH_ROWS:
            self._flush()

    def trial(self, record: TrialRecord) -> None:
        correct = is_correct(record)
        verdict = "" if correct is None else (", correct" if correct else ", wrong")
        text = (f"trial {record.trial} ({record.phase} {record.phase_trial}): {record.outcome}, "
                f"choice {record.choice}, food {record.food_arm}{verdict}, "
                f"{record.decisions} decisions, {record.sim_time_s:.1f} s sim, "
                f"WG {record.wg_nodes} nodes / {record.wg_edges} arcs")
        level = "WARN" if record.outcome == "timeout" else "INFO"
        self._now()
        self.rec.log(P.EVENTS, rr.TextLog(text, level=level))
        if len(self._path) > 1:
            self._past.append(self._path)
            self.rec.log(P.PAST_PATHS, scene.past_paths(self._past))

    def close(self) -> None:
        """Flush and finish the file (idempotent)."""
        if self._closed:
            return
        self._closed = True
        self._flush()       # a run cut short still records its last, partial trial
        self.rec.flush()
        self.rec.disconnect()

    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- helpers ------------------------------------------------------------------------
    def _sim_time(self, t: float) -> float:
        """Keep sim_time monotonic even if a world restarts its clock between trials."""
        if t + self._sim_offset < self._sim_last:
            self._sim_offset = self._sim_last - t
        self._sim_last = t + self._sim_offset
        return self._sim_last

    def _flush(self) -> None:
        self._buf.flush(self.rec)

    def _now(self) -> None:
        """Put the stream's clock at the latest decision, for the row-wise logs."""
        self.rec.set_time(P.DECISION_TIMELINE, sequence=self.decision)
        self.rec.set_time(P.SIM_TIMELINE, duration=self._sim_last)
