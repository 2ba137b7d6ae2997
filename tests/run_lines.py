"""Test helper: the trial lines of a run folder, without what varies from run to run."""

from __future__ import annotations

import json
from pathlib import Path


def trial_lines(folder: Path) -> list[dict]:
    """trials.jsonl without wall times."""
    out = []
    for line in (folder / "trials.jsonl").read_text().splitlines():
        rec = json.loads(line)
        rec.pop("wall_time_s")
        out.append(rec)
    return out
