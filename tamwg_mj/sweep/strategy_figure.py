"""Place against response on probe trials [Packard & McGaugh 1996]: one panel per probe
(day 8, day 16 in configs/packard.toml), the groups side by side, the share of rats that
went to the trained place and that made the trained turn, each with its 95% Wilson
interval over seeds."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

from tamwg_mj.sweep.names import STRATEGY_STEM  # noqa: F401  (its callers' name)
from tamwg_mj.sweep.style import COLUMN_IN, FOOD, GREY, STYLE, TRAINED, figure, plt, save

# What each strategy is drawn as: its colour and its offset beside the group's tick.
_SHOWN = (("place", FOOD, -0.16, "place: the trained food's arm"),
          ("response", TRAINED, 0.0, "response: the trained turn"),
          ("other", GREY, 0.16, "other arm or none"))
# Groups of a probe_lesion grid, by the value: the rats' inactivations at test.
LESION_LABELS = {"none": "intact", "wg": "WG cut\nat probes", "tam": "TAM cut\nat probes"}


def group_label(setting: dict[str, Any]) -> str:
    """A group's tick: the probe lesion by name, any other key as key=value."""
    parts = []
    for key, value in setting.items():
        if key == "model.probe_lesion" and value in LESION_LABELS:
            parts.append(LESION_LABELS[value])
        else:
            parts.append(f"{key.rsplit('.', 1)[-1]}={value}")
    return "\n".join(parts) or "all seeds"


def strategy_figure(groups: Sequence[tuple[str, dict[str, Any]]], stem: Path,
                    world: str) -> list[Path]:
    """``groups``: (tick label, aggregate ``strategies``) in order; a panel per probe of the
    first phase with scored probes (every group runs the same protocol)."""
    phase = sorted(groups[0][1])[0]
    probes = groups[0][1][phase]["probes"]
    with plt.rc_context(STYLE):
        width = max(COLUMN_IN, 0.75 * len(groups) * len(probes) + 1.0)
        fig = figure(width, 2.5, layout="constrained")
        axes = fig.subplots(1, len(probes), sharey=True, squeeze=False)[0]
        for ax, (k, probe) in zip(axes, enumerate(probes)):
            for i, (_, strategies) in enumerate(groups):
                entry = strategies.get(phase, {}).get("probes", [])[k:k + 1]
                for key, colour, dx, label in _SHOWN:
                    if not entry or entry[0][key]["mean"] is None:
                        continue
                    stat = entry[0][key]
                    m, (lo, hi) = stat["mean"], stat["ci95"]
                    ax.errorbar([i + dx], [m], yerr=[[m - lo], [hi - m]], fmt="o", ms=3.2,
                                color=colour, elinewidth=0.7, capsize=1.5, zorder=3,
                                label=label if i == 0 and k == 0 else None)
            ax.set_xticks(range(len(groups)), [g for g, _ in groups], fontsize=6)
            ax.set_xlim(-0.5, len(groups) - 0.5)
            ax.set_ylim(-0.04, 1.04)
            ax.axhline(0.5, color=GREY, lw=0.5, ls=":")
            ax.grid(alpha=0.3, axis="y", lw=0.4)
            ax.set_title(f"probe {probe['probe']} (trial {probe['phase_trial']} of "
                         f"{phase})", fontsize=6.5)
        axes[0].set_ylabel("share of rats")
        fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncol=3,
                   handletextpad=0.2, columnspacing=0.9)
        n = max(p["n"] for _, s in groups for p in s.get(phase, {}).get("probes", []))
        title = f"Place or response on the probes ({world} world, {n} seeds; bars: 95% CI)"
        fig.suptitle(title, x=0.02, ha="left", fontsize=7.5)
        return save(fig, stem, title)
