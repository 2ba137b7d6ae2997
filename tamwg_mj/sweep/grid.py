"""Parameter grids: ``tamwg sweep --set KEY=V1,V2 [--set KEY2=...]`` crossed with the seeds.

Each combination of values is a *group*: its seeds run in ``OUT/<group>/seed-NNN/`` and it
gets its own aggregate, exactly as a plain sweep of that setting would. The group's name is
the setting itself (``model.lesion=wg``, several keys joined by ``,``), with anything unsafe
in a file name percent-escaped, so the folder says what ran in it. Every combination is
built with the normal config validation before anything runs or is written.
"""

from __future__ import annotations

import hashlib
import itertools
import math
import re
from dataclasses import dataclass
from typing import Any, Sequence

from tamwg_mj.config.dump import toml_value as toml_text
from tamwg_mj.config.loader import convert, read_toml, to_dict
from tamwg_mj.config.overrides import parse_value, split_setting, split_values
from tamwg_mj.config.run import RunConfig, run_config_from
from tamwg_mj.errors import UserError
from tamwg_mj.sweep.scheduler import MAX_SEEDS

GROUPS_FILE = "groups.json"
GROUPS_FORMAT = 1
MAX_RUNS = MAX_SEEDS         # runs in all (groups x seeds): the seed cap, for the whole grid
MAX_GROUPS = 1000            # settings: each is validated, gets a folder, figures, a column
MAX_NAME = 200               # bytes of a group folder's name (file systems allow 255)
# Keys the sweep's own flags own: the seeds come from --seeds.
_NOT_SET = {"seed": "the seeds come from --seeds: drop --set seed"}
_SAFE = re.compile(r"[A-Za-z0-9._+-]")
# A group folder: a config key, '=', escaped value characters (and a hash if shortened).
GROUP_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_.]*=[A-Za-z0-9._+%=,-]*(~[0-9a-f]{12})?$")


@dataclass(frozen=True)
class Group:
    """One setting of the grid: its folder name and its (key, value) pairs."""

    name: str
    setting: tuple[tuple[str, Any], ...]

    def worker_sets(self) -> list[str]:
        """``KEY=VALUE`` with the value as TOML text, for the worker's --set."""
        return [f"{k}={toml_text(v)}" for k, v in self.setting]

    def as_json(self) -> dict[str, Any]:
        return {"name": self.name, "setting": {k: to_dict(v) for k, v in self.setting}}


@dataclass(frozen=True)
class Grid:
    keys: tuple[str, ...]
    groups: tuple[Group, ...]
    configs: tuple[RunConfig, ...]      # one per group, validated

    def document(self, seeds: Sequence[int]) -> dict[str, Any]:
        """groups.json: which folder holds which setting."""
        return {"kind": "tamwg-sweep-groups", "format_version": GROUPS_FORMAT,
                "keys": list(self.keys), "seeds": list(seeds),
                "groups": [g.as_json() for g in self.groups]}


def is_group_name(name: str) -> bool:
    return bool(GROUP_NAME.match(name))


def _shown(text: str) -> str:
    """Text for a one-line message: as given, or its repr when it holds unprintables."""
    return text if text.isprintable() else repr(text)


def _escape(text: str) -> str:
    return "".join(ch if _SAFE.match(ch) else "".join(f"%{b:02X}" for b in ch.encode())
                   for ch in text)


def _text(value: Any) -> str:
    return value if isinstance(value, str) else toml_text(value).replace(", ", ",")


def group_name(setting: Sequence[tuple[str, Any]]) -> str:
    """``key=value,key2=value2``, strings bare and other values as TOML, escaped; a name too
    long for a folder keeps its start and ends in a hash of the whole."""
    # Lists without their blanks: fewer escapes (the names are checked to stay unique).
    name = ",".join(f"{k}={_escape(_text(v))}" for k, v in setting)
    if len(name) > MAX_NAME:
        digest = hashlib.sha256(name.encode()).hexdigest()[:12]
        name = f"{name[:MAX_NAME - 13]}~{digest}"
    return name


def parse_specs(specs: Sequence[str], n_seeds: int) -> list[tuple[str, Any, list[str]]]:
    """``--set`` texts -> (key, its type, value texts), keys checked, the run count capped."""
    out: list[tuple[str, Any, list[str]]] = []
    for spec in specs:
        key = spec.partition("=")[0].strip()
        if key in _NOT_SET:
            raise UserError(f"--set {key}: {_NOT_SET[key]}")
        key, tp, values = split_setting(RunConfig, spec, {k: None for k, _, _ in out},
                                        "KEY=V1,V2,... (e.g. model.lesion=none,wg)")
        out.append((key, tp, split_values(values, f"--set {key}")))
    n_groups = math.prod(len(v) for _, _, v in out)        # before building any combination
    counts = " x ".join(f"{len(v)} {k}" for k, _, v in out)
    if n_groups > MAX_GROUPS:
        raise UserError(f"--set: {n_groups} settings ({counts}); at most {MAX_GROUPS} are "
                        "allowed: give fewer values")
    if n_seeds * n_groups > MAX_RUNS:
        raise UserError(f"--set: {n_seeds * n_groups} runs ({n_seeds} seeds x {counts}); at "
                        f"most {MAX_RUNS} are allowed: give fewer values or seeds")
    return out


def _config(data: dict[str, Any], overrides: dict[str, Any],
            setting: Sequence[tuple[str, Any]], shown: str) -> RunConfig:
    try:
        return run_config_from(data, overrides, dict(setting))
    except UserError as exc:
        raise UserError(f"--set {shown}: {exc}") from None


def build_grid(specs: Sequence[str], n_seeds: int, config: Any,
               overrides: dict[str, Any]) -> Grid:
    """Parse and validate the whole grid: each value's type, then every combination as a
    whole config (a value may be valid only beside another key's value)."""
    parsed = parse_specs(specs, n_seeds)
    data = read_toml(config) if config is not None else {}
    axes: list[list[Any]] = []
    for key, tp, texts in parsed:
        if overrides.get(key) is not None:
            flag = "--" + key.replace("_", "-")
            raise UserError(f"--set {key} and {flag} both set {key}: give one of them")
        seen: dict[str, str] = {}
        axis = []
        for text in texts:
            raw = parse_value(text, f"--set {key}")
            try:     # as the config will hold it (1 for a float key is 1.0); ranges and
                # the rules between keys are checked on whole configs below
                value = convert(raw, tp, key, multiline=True)
            except UserError as exc:
                raise UserError(f"--set {key}={_shown(text)}: {exc}") from None
            name = group_name([(key, value)])
            if name in seen:
                raise UserError(f"--set {key}: {_shown(seen[name])} and {_shown(text)} are the "
                                "same value: give each value once")
            seen[name] = text
            axis.append(value)
        axes.append(axis)
    keys = tuple(k for k, _, _ in parsed)
    groups, configs, names = [], [], set()
    for values in itertools.product(*axes):
        setting = tuple(zip(keys, values))
        name = group_name(setting)
        if name in names:
            raise UserError(f"--set: two settings share the folder name '{name}': give "
                            "values that differ in their text")
        names.add(name)
        shown = " with ".join(f"{k}={toml_text(v)}" for k, v in setting)
        configs.append(_config(data, overrides, setting, _shown(shown)))
        groups.append(Group(name, setting))
    return Grid(keys, tuple(groups), tuple(configs))
