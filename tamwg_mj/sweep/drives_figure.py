"""Hirsh's figure: per session, the share of trials on which the rat ran to the arm of what
it was deprived of, hungry and thirsty sessions marked apart, with 95% intervals."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from tamwg_mj.sweep.style import COLUMN_IN, FOOD, STYLE, TRAINED, figure, plt, save

DRIVES = "drives"
MARKERS = {"hunger": ("o", FOOD, "hungry: food arm"), "thirst": ("s", TRAINED,
                                                                 "thirsty: water arm")}


def drive_sessions(agg: dict[str, Any], stem: Path) -> list[Path]:
    sessions = agg["drives"]["sessions"]
    title = f"Hungry and thirsty sessions ({agg['world']}, {len(agg['seeds'])} seeds; 95% CI)"
    with plt.rc_context(STYLE):
        fig = figure(COLUMN_IN, 2.6, layout="constrained")
        ax = fig.subplots()
        for drive, (marker, colour, label) in MARKERS.items():
            pts = [(k, s["goal_rate"]) for k, s in enumerate(sessions, 1)
                   if s["drive"] == drive and s["goal_rate"].get("mean") is not None]
            if not pts:
                continue
            xs = [k for k, _ in pts]
            ps = [r["mean"] for _, r in pts]
            lo = [r["mean"] - r["ci95"][0] for _, r in pts]
            hi = [r["ci95"][1] - r["mean"] for _, r in pts]
            ax.errorbar(xs, ps, yerr=[lo, hi], fmt=marker, color=colour, ms=3.5, lw=0.8,
                        capsize=1.5, ls="none", label=label)
        ax.axhline(0.5, color="0.5", lw=0.5, ls=":")
        ax.set_ylim(-0.03, 1.03)
        ax.set_xticks(range(1, len(sessions) + 1))
        ax.set_xlabel("session")
        ax.set_ylabel("trials to the arm of\nthe deprived drive")
        fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=2,
                   fontsize=6)
        fig.suptitle(title, x=0.02, ha="left", fontsize=7)
        return save(fig, stem, title)
