"""A one-line progress bar on stderr: phase, trial and the last choice."""

from __future__ import annotations

import time
from typing import TextIO

from tamwg_mj.config.run import RunConfig
from tamwg_mj.runner.trial import TrialRecord


class Progress:
    def __init__(self, cfg: RunConfig, stream: TextIO) -> None:
        self.phases = [(p.name, p.trials) for p in cfg.phase]
        self.total = sum(n for _, n in self.phases)
        self.stream = stream
        self.done = 0
        self.phase_name = ""
        self.t0 = time.perf_counter()
        self.tty = stream.isatty()

    def phase(self, name: str) -> None:
        self.phase_name = name
        # A phase may have ended early (habituation once both arms are seen): recount.
        names = [n for n, _ in self.phases]
        if name in names:
            self.total = self.done + sum(n for _, n in self.phases[names.index(name):])

    def trial(self, rec: TrialRecord) -> None:
        self.done += 1
        width = 24
        filled = int(width * self.done / max(self.total, 1))
        bar = "#" * filled + "-" * (width - filled)
        probe = f" probe({rec.maze})" if rec.probe else ""
        line = (f"[{bar}] {self.done:3d}/{self.total} {rec.phase} {rec.phase_trial:2d}{probe} "
                f"choice={rec.choice:<5} {rec.outcome:<7} nodes={rec.wg_nodes} "
                f"{time.perf_counter() - self.t0:6.1f}s")
        if self.tty:
            self.stream.write("\r" + line)
        else:
            self.stream.write(line + "\n")
        self.stream.flush()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()
