"""Dotted config keys set from the command line (``model.lesion=wg``), as TOML values.

A value is read as a TOML value (``0.5``, ``true``, ``"wg"``, ``[1.0, 0.1, 0.1]``); text that
is not TOML but a bare word (``wg``, ``kinematic``) is the string itself, so string keys need
no quotes. The key is checked against the config's dataclasses before anything is built, so
an unknown key or a table named as a key is one line that says what the keys are.
"""

from __future__ import annotations

import dataclasses
import difflib
import re
import tomllib
import typing
from typing import Any, Mapping

from tamwg_mj.errors import ConfigError, UserError

_BARE = re.compile(r"^[A-Za-z0-9_.+/-]+$")
_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")
_CLOSE = {"]": "[", "}": "{"}


def parse_value(text: str, what: str) -> Any:
    """One value: TOML, or a bare word as a string; UserError naming ``what`` otherwise."""
    try:
        doc = tomllib.loads(f"v = {text}")
    except tomllib.TOMLDecodeError:
        doc = None
    except (RecursionError, ValueError):     # nested too deep, an integer too long
        raise UserError(f"{what}: {text[:40]!r} is not a usable value: give a number, true, "
                        "false, a word or a [list]") from None
    if doc is not None and list(doc) == ["v"]:
        return doc["v"]
    if _BARE.match(text):
        return text
    raise UserError(f"{what}: {text!r} is not a TOML value: quote a string (\"...\") or give "
                    "a number, true, false or a [list]")


def split_values(text: str, what: str) -> list[str]:
    """'a,b,[1, 2],"x,y"' -> ['a', 'b', '[1, 2]', '"x,y"']: commas inside brackets or
    quotes do not split."""
    items, depth, quote, start, escaped = [], [], "", 0, False
    for i, ch in enumerate(text):
        if quote:
            if escaped:
                escaped = False
            elif ch == "\\" and quote == '"':     # a basic string's escape
                escaped = True
            elif ch == quote:
                quote = ""
        elif ch in "\"'":
            quote = ch
        elif ch in "[{":
            depth.append(ch)
        elif ch in "]}":
            if not depth or depth.pop() != _CLOSE[ch]:
                raise UserError(f"{what}: '{ch}' closes nothing in {text!r}: balance the "
                                "brackets")
        elif ch == "," and not depth:
            items.append(text[start:i].strip())
            start = i + 1
    if quote or depth:
        raise UserError(f"{what}: {text!r} leaves a quote or bracket open: close it")
    items.append(text[start:].strip())
    if any(not item for item in items):
        raise UserError(f"{what}: an empty value in {text!r}: give values separated by "
                        "single commas")
    return items


def split_setting(cls: type, spec: str, seen: Mapping[str, Any], example: str,
                  flag: str = "--set") -> tuple[str, Any, str]:
    """``KEY=TEXT`` -> (key, its annotated type in ``cls``, text): the key checked, and
    refused when ``seen`` holds it; ``example`` shows the form in the message."""
    key, eq, text = spec.partition("=")
    key = key.strip()
    shown = spec if spec.isprintable() else repr(spec)
    if not eq or not key:
        raise UserError(f"{flag} {shown}: expected {example}")
    if key in seen:
        raise UserError(f"{flag} {key} is given twice: give it in one {flag}")
    try:
        tp = check_key(cls, key)
    except UserError as exc:
        raise UserError(f"{flag} {key if key.isprintable() else repr(key)}: {exc}") from None
    return key, tp, text.strip()


def parse_settings(cls: type, specs: list[str], flag: str = "--set") -> dict[str, Any]:
    """``KEY=VALUE`` texts -> {dotted key: value}: each key checked against ``cls``, given
    once, with one value (``parse_value``'s)."""
    out: dict[str, Any] = {}
    for spec in specs:
        key, _, text = split_setting(cls, spec, out, "KEY=VALUE (e.g. model.lesion=wg)", flag)
        values = split_values(text, f"{flag} {key}")
        if len(values) > 1:
            raise UserError(f"{flag} {key}: one value for one run, got {len(values)}; "
                            f"tamwg sweep --set {key}={text} runs each")
        out[key] = parse_value(values[0], f"{flag} {key}")
    return out


def check_key(cls: type, key: str) -> Any:
    """The annotated type of dotted ``key`` in config dataclass ``cls``, which must name a
    value: every part a field, every part but the last a table, the last a value (not a
    table, not a list of tables)."""
    if not _KEY.match(key):
        raise UserError(f"{key!r} is not a config key: give a dotted key as `tamwg config` "
                        "lists them (e.g. model.lesion)")
    tp: Any = cls
    parts = key.split(".")
    for depth, name in enumerate(parts):
        here = ".".join(parts[:depth + 1])
        if not dataclasses.is_dataclass(tp):
            raise ConfigError(".".join(parts[:depth]), f"is a value, not a table: '{key}' is "
                              "not a config key")
        fields = {f.name: f for f in dataclasses.fields(tp) if f.init}
        if name not in fields:
            close = difflib.get_close_matches(name, list(fields), n=1, cutoff=0.6)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ConfigError(here, f"unknown key{hint}; known keys here: "
                              f"{', '.join(sorted(fields))}")
        tp = typing.get_type_hints(tp)[name]
        if typing.get_origin(tp) is tuple and any(dataclasses.is_dataclass(a)
                                                  for a in typing.get_args(tp)):
            raise ConfigError(here, "is a list of tables ([[...]]), which --set cannot vary: "
                              "write one config file per setting and sweep each")
    if dataclasses.is_dataclass(tp):
        raise ConfigError(key, "is a table, not a value: name one of its keys "
                          "(`tamwg config` lists them)")
    return tp


def apply_settings(data: dict[str, Any], settings: Mapping[str, Any]) -> dict[str, Any]:
    """A copy of the parsed TOML ``data`` with each dotted key set (tables made as needed)."""
    out = _copy_tables(data)
    for key, value in settings.items():
        table = out
        parts = key.split(".")
        for depth, name in enumerate(parts[:-1]):
            table = table.setdefault(name, {})
            if not isinstance(table, dict):
                raise ConfigError(".".join(parts[:depth + 1]), "must be a table in the config "
                                  "file: fix the file")
        table[parts[-1]] = value
    return out


def _copy_tables(data: dict[str, Any]) -> dict[str, Any]:
    return {k: _copy_tables(v) if isinstance(v, dict) else v for k, v in data.items()}
