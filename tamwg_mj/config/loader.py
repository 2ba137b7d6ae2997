"""Build frozen dataclasses from TOML tables, with one-line errors that name the key.

Every config section is a frozen dataclass whose fields carry their defaults; this module turns a
parsed TOML table into such a dataclass, refusing unknown keys (with a did-you-mean), wrong types
and, through each dataclass's ``__post_init__``, out-of-range values.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import re
import tomllib
import types
import typing
import unicodedata
from pathlib import Path
from typing import Any, TypeVar

from tamwg_mj.errors import ConfigError, UserError, require  # noqa: F401 (re-exported)

T = TypeVar("T")


MAX_CONFIG_BYTES = 10 * 2**20   # a config is text; anything larger is the wrong file


def read_toml(path: str | Path) -> dict[str, Any]:
    """Parse a TOML file; a missing, unreadable or malformed file is a UserError naming it."""
    p = Path(path)
    try:
        if p.exists() and not p.is_dir() and not p.is_file():
            raise UserError(f"config file '{p}' is not a regular file: give the path of a "
                            ".toml file")
        with p.open("rb") as fh:
            data = fh.read(MAX_CONFIG_BYTES + 1)
    except FileNotFoundError:
        raise UserError(f"config file '{p}' not found: check the path given to --config") from None
    except IsADirectoryError:
        raise UserError(f"config file '{p}' is a folder: give the path of a .toml file") from None
    except NotADirectoryError:
        raise UserError(f"config file '{p}': a part of the path is a file, not a folder: "
                        "check the path") from None
    except OSError as exc:
        raise UserError(f"cannot read config file '{p}' ({exc.strerror}): check the path and "
                        "its permissions") from None
    if len(data) > MAX_CONFIG_BYTES:
        raise UserError(f"config file '{p}' is larger than {MAX_CONFIG_BYTES // 2**20} MB: "
                        "give a TOML config file")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise UserError(f"config file '{p}' is not UTF-8 text (byte {exc.start}): give a "
                        "TOML config file") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"config file '{p}' is not valid TOML: {exc}") from None
    except RecursionError:
        raise UserError(f"config file '{p}' nests too deeply to be a config") from None
    except ValueError as exc:       # e.g. an integer too long for Python to convert
        raise UserError(f"config file '{p}' is not a usable TOML file ({exc})") from None


def _type_name(tp: Any) -> str:
    return getattr(tp, "__name__", str(tp))


MAX_STRING = 4096         # characters of a name or label
MAX_TEXT = 100_000        # characters of a multi-line text (a maze layout)
# Characters no config string may hold: control characters (they corrupt one-line logs and
# terminals), unpaired surrogates, and line/paragraph separators.
_BAD_CATEGORIES = {"Cc", "Cs", "Zl", "Zp"}


def _check_string(value: str, key: str, multiline: bool) -> str:
    limit = MAX_TEXT if multiline else MAX_STRING
    if len(value) > limit:
        raise ConfigError(key, f"is {len(value)} characters long; at most {limit} are allowed")
    for ch in value:
        if multiline and ch in "\n\r":
            continue
        if unicodedata.category(ch) in _BAD_CATEGORIES:
            raise ConfigError(key, f"holds the control character U+{ord(ch):04X}; use "
                              "printable characters only")
    return value


def convert(value: Any, tp: Any, key: str, multiline: bool = False,
             siblings: tuple[str, ...] = ()) -> Any:
    """Convert one TOML value to the annotated type, or raise ConfigError naming ``key``
    (``siblings``: the other keys of its table, for a did-you-mean)."""
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        inner = [a for a in args if a is not type(None)]
        errors = []
        for a in inner:
            try:
                return convert(value, a, key, multiline)
            except ConfigError as exc:
                errors.append(exc.problem)
        raise ConfigError(key, errors[0] if errors else "unsupported value")
    if origin is dict:
        return _named_tables(value, args[1], key, siblings)
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, dict):
            raise ConfigError(key, f"expected a table, got {type(value).__name__}")
        return build(tp, value, prefix=key)
    if origin is tuple:
        if not isinstance(value, (list, tuple)):
            raise ConfigError(key, f"expected an array, got {type(value).__name__}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(convert(v, args[0], f"{key}[{i}]") for i, v in enumerate(value))
        if len(value) != len(args):
            raise ConfigError(key, f"expected an array of {len(args)} values, got {len(value)}")
        return tuple(convert(v, a, f"{key}[{i}]") for i, (v, a) in enumerate(zip(value, args)))
    if origin is typing.Literal:
        if value not in args:
            choices = ", ".join(repr(a) for a in args)
            raise ConfigError(key, f"must be one of {choices}, got {value!r}")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(key, f"expected true or false, got {value!r}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(key, f"expected an integer, got {value!r}")
        if not -2**63 <= value < 2**63:
            raise ConfigError(key, f"{value} does not fit a 64-bit integer")
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(key, f"expected a number, got {value!r}")
        try:
            number = float(value)
        except OverflowError:
            number = math.inf
        if not math.isfinite(number):
            raise ConfigError(key, f"must be a finite number, got {value!r}")
        return number
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(key, f"expected a string, got {value!r}")
        return _check_string(value, key, multiline)
    raise ConfigError(key, f"unsupported config type {_type_name(tp)}")


MAX_NAMED = 16            # named tables in one table (``[mazes.NAME]``)
# A name that is a TOML bare key, so config.toml writes it back as it was read.
_NAME_RE = re.compile(r"[A-Za-z0-9_-]{1,64}")


def _named_tables(value: Any, tp: Any, key: str, siblings: tuple[str, ...]) -> dict[str, Any]:
    """``[key.NAME]`` tables: name -> a ``tp`` dataclass, each name a TOML bare key."""
    if not isinstance(value, dict):
        raise ConfigError(key, f"expected tables [{key}.NAME], got {type(value).__name__}")
    if len(value) > MAX_NAMED:
        raise ConfigError(key, f"{len(value)} tables; at most {MAX_NAMED} are allowed")
    out = {}
    for name, table in value.items():
        if not isinstance(table, dict):     # a key written into [mazes] for [maze]
            close = difflib.get_close_matches(key.rsplit(".", 1)[-1], siblings, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ConfigError(f"{key}.{name}", f"[{key}] holds named tables [{key}.NAME], "
                              f"not keys{hint}")
        if not _NAME_RE.fullmatch(name):
            raise ConfigError(f"{key}.{name}", "a name is 1 to 64 letters, digits, '_' or "
                              "'-': rename the table")
        out[name] = convert(table, tp, f"{key}.{name}")
    return out


def build(cls: type[T], data: dict[str, Any] | None = None, *, prefix: str = "") -> T:
    """Instantiate dataclass ``cls`` from ``data``; fields absent from ``data`` keep defaults."""
    data = dict(data or {})
    # Old key names a table still accepts (``ALIASES = {"old": "new"}`` on the dataclass).
    for old, new in getattr(cls, "ALIASES", {}).items():
        if old in data:
            full = f"{prefix}.{old}" if prefix else old
            if new in data and data[new] != data[old]:
                raise ConfigError(full, f"is the old name of '{new}', which is also given: "
                                  "keep one of them")
            data[new] = data.pop(old)
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    for key in data:
        if key not in fields:
            full = f"{prefix}.{key}" if prefix else key
            close = difflib.get_close_matches(key, list(fields), n=1, cutoff=0.6)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            known = ", ".join(sorted(fields))
            raise ConfigError(full, f"unknown key{hint}; known keys here: {known}")
    kwargs = {}
    for name, value in data.items():
        full = f"{prefix}.{name}" if prefix else name
        kwargs[name] = convert(value, hints[name], full,
                               multiline=name in getattr(cls, "MULTILINE", ()),
                               siblings=tuple(f for f in fields if f != name))
    try:
        return cls(**kwargs)
    except ConfigError as exc:
        if prefix and not exc.key.startswith(prefix):
            raise ConfigError(f"{prefix}.{exc.key}", exc.problem) from None
        raise


def to_dict(obj: Any) -> Any:
    """A JSON/TOML-friendly copy of a (nested) config dataclass."""
    if dataclasses.is_dataclass(obj):
        return {f.name: to_dict(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, (list, tuple)):
        return [to_dict(v) for v in obj]
    if isinstance(obj, dict):
        return {k: to_dict(v) for k, v in obj.items()}
    return obj

