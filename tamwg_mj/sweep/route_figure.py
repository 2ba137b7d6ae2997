"""The routes figure (a maze with ``[[maze.routes]]``): one panel per phase with food, the
share taking each route with its 95% interval, one colour per group (a grid's settings side
by side, or the one group of a plain sweep). An open phase shows its last trials' first
routes; a phase with blocks the first route after the rat met a block (its detour)."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

from tamwg_mj.sweep.names import ROUTES_STEM
from tamwg_mj.sweep.style import FOOD, OTHER, STYLE, TRAINED, WIDE_IN, figure, plt, save

ROUTES = ROUTES_STEM
COLOURS = (FOOD, TRAINED, OTHER, "#CC79A7", "#56B4E9", "#D55E00")


def _stat(routes: dict[str, Any], phase: str, name: str) -> dict[str, Any] | None:
    if phase in routes["open"]:
        return routes["open"][phase].get(name)
    if phase in routes["blocked"]:
        return routes["blocked"][phase]["first_after_block"].get(name)
    return None


def _subtitle(groups: Sequence[tuple[str, dict[str, Any]]], phase: str) -> str:
    routes = groups[0][1]["routes"]
    if phase in routes["open"]:
        return f"{phase}\nfirst route, last {routes['open'][phase]['last_trials']} trials"
    b = routes["blocked"][phase]
    # Seeds that never met the block have no detour: counted per group.
    never = ", ".join(str(a["routes"]["blocked"][phase]["never_met"]) for _, a in groups)
    return (f"{phase} (block {', '.join(b['blocks'])})\nroute after meeting it "
            f"(never met: {never} of {len(groups[0][1]['seeds'])})")


def route_shares(groups: Sequence[tuple[str, dict[str, Any]]], stem: Path) -> list[Path]:
    """``groups``: (label, a group's aggregate) pairs; the label "" for a plain sweep."""
    first = groups[0][1]["routes"]
    names, phases = first["names"], first["order"]
    with plt.rc_context(STYLE):
        cols = min(len(phases), 2)
        rows = (len(phases) + cols - 1) // cols
        fig = figure(WIDE_IN * 0.75, 1.8 * rows + 0.5, layout="constrained")
        axes = fig.subplots(rows, cols, squeeze=False)
        width = 0.7 / max(len(groups), 1)
        for k, phase in enumerate(phases):
            ax = axes.flat[k]
            for g, (label, agg) in enumerate(groups):
                routes = agg["routes"]
                for i, name in enumerate(names):
                    stat = _stat(routes, phase, name)
                    if stat is None or stat["mean"] is None:
                        continue
                    x = i + (g - (len(groups) - 1) / 2) * width
                    lo, hi = stat["ci95"]
                    ax.bar(x, stat["mean"], width * 0.9, color=COLOURS[g % len(COLOURS)],
                           alpha=0.85, label=(label or "share") if i == 0 else None)
                    ax.errorbar([x], [stat["mean"]], yerr=[[stat["mean"] - lo],
                                                          [hi - stat["mean"]]],
                                fmt="none", ecolor="k", elinewidth=0.7, capsize=1.8)
            ax.set_xticks(range(len(names)), names)
            ax.set_ylim(0, 1.05)
            ax.set_ylabel("share of trials" if phase in first["open"] else "share of seeds")
            ax.set_title(_subtitle(groups, phase), fontsize=6.5)
            ax.grid(alpha=0.3, axis="y", lw=0.4)
        for ax in list(axes.flat)[len(phases):]:
            ax.set_visible(False)
        if any(label for label, _ in groups):
            fig.legend(*axes.flat[0].get_legend_handles_labels(), loc="outside lower center",
                       ncol=len(groups))
        agg0 = groups[0][1]
        title = (f"Routes and detours ({agg0['world']} world, {len(agg0['seeds'])} seeds"
                 f"{' a group' if len(groups) > 1 else ''}); bars: 95% intervals")
        fig.suptitle(title, fontsize=7.5)
        return save(fig, stem, title)
