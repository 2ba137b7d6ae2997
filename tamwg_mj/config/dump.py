"""Write a config dataclass back out as commented TOML, and list every key for the README.

The comments come from the dataclasses' own source (``name: type = default  # comment``), so
``configs/default.toml`` and the README's key table cannot drift from the code.
"""

from __future__ import annotations

import ast
import dataclasses
import functools
import inspect
import re
import sys
from typing import Any, Iterator

_FIELD_RE = re.compile(r"^\s+(\w+)\s*:\s*[^=#]+?(?:=[^#]*)?#\s*(.+)$")
_CONT_RE = re.compile(r"^\s{20,}#\s*(.+)$")


@functools.cache
def _module_classes(module_name: str) -> tuple[list[str], dict[str, tuple[int, int]]]:
    """A module's source lines, and each of its classes' qualified name -> (first, last)
    line, decorators included: one parse a module (``inspect.getsource`` parses the module
    again for every class it is asked for, 0.1 s of a run's start)."""
    lines = inspect.getsource(sys.modules[module_name]).splitlines()
    spans: dict[str, tuple[int, int]] = {}

    def walk(node: ast.AST, prefix: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.ClassDef):
                name = prefix + child.name
                first = min([child.lineno, *(d.lineno for d in child.decorator_list)])
                spans.setdefault(name, (first, child.end_lineno or child.lineno))
                walk(child, name + ".")
    walk(ast.parse("\n".join(lines)), "")
    return lines, spans


def _class_lines(cls: type) -> list[str]:
    try:
        lines, spans = _module_classes(cls.__module__)
    except (OSError, TypeError, KeyError, SyntaxError):
        spans = {}
    if cls.__qualname__ not in spans:      # e.g. a class defined in a function
        return inspect.getsource(cls).splitlines()
    first, last = spans[cls.__qualname__]
    return lines[first - 1:last]


def field_comments(cls: type) -> dict[str, str]:
    """name -> trailing comment of each field line in the class body."""
    return dict(_field_comments(cls))


@functools.cache
def _field_comments(cls: type) -> dict[str, str]:
    out: dict[str, str] = {}
    try:
        lines = _class_lines(cls)
    except (OSError, TypeError):
        return out
    last = None
    for line in lines:
        m = _FIELD_RE.match(line)
        if m and m.group(1) not in out:
            last = m.group(1)
            out[last] = m.group(2).strip()
        elif last is not None and _CONT_RE.match(line):
            # A comment-only line right below a field's comment continues it.
            out[last] += " " + _CONT_RE.match(line).group(1).strip()
        else:
            last = None
    return out


# TOML basic-string escapes; any other control character is written as \uXXXX, so every
# string (a multi-line layout, a name with a tab) reads back as itself.
_ESCAPES = {"\\": "\\\\", '"': '\\"', "\n": "\\n", "\t": "\\t", "\r": "\\r",
            "\b": "\\b", "\f": "\\f"}


def _code(ch: str) -> str:
    return f"\\u{ord(ch):04x}" if ord(ch) <= 0xFFFF else f"\\U{ord(ch):08x}"


def toml_value(v: Any) -> str:
    """One value as TOML text that reads back as itself."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return '"' + "".join(_ESCAPES.get(ch, ch if ch.isprintable() or ch == " "
                                         else _code(ch)) for ch in v) + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict) and not v:
        return "{}"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def _is_table_list(v: Any) -> bool:
    return isinstance(v, tuple) and bool(v) and all(dataclasses.is_dataclass(x) for x in v)


def _is_named_tables(v: Any) -> bool:
    """A dict of config tables (``[mazes.NAME]``); an empty one writes nothing."""
    return isinstance(v, dict) and all(dataclasses.is_dataclass(x) for x in v.values())


def _emit(obj: Any, path: str, out: list[str]) -> None:
    comments = field_comments(type(obj))
    scalars, tables, table_lists = [], [], []
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        if dataclasses.is_dataclass(v):
            tables.append((f.name, v))
        elif _is_named_tables(v):
            # Names are TOML bare keys (the loader checks): [mazes.NAME] reads back as written.
            tables.extend((f"{f.name}.{name}", item) for name, item in v.items())
        elif _is_table_list(v):
            table_lists.append((f.name, v))
        else:
            scalars.append((f.name, v))
    for name, v in scalars:
        note = f"  # {comments[name]}" if name in comments else ""
        out.append(f"{name} = {toml_value(v)}{note}")
    for name, v in tables:
        full = f"{path}.{name}" if path else name
        out.append("")
        out.append(f"[{full}]")
        _emit(v, full, out)
    for name, items in table_lists:
        full = f"{path}.{name}" if path else name
        for item in items:
            out.append("")
            out.append(f"[[{full}]]")
            _emit(item, full, out)


def to_toml(obj: Any, header: str = "") -> str:
    """Commented TOML text for a (nested) config dataclass."""
    out = [f"# {line}" if line else "#" for line in header.splitlines()]
    if out:
        out.append("")
    _emit(obj, "", out)
    return "\n".join(out).rstrip() + "\n"


def iter_keys(obj: Any, path: str = "") -> Iterator[tuple[str, Any, str]]:
    """(dotted key, default, comment) for every scalar key, depth first."""
    comments = field_comments(type(obj))
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        full = f"{path}.{f.name}" if path else f.name
        if dataclasses.is_dataclass(v):
            yield from iter_keys(v, full)
        elif _is_named_tables(v) and v:
            for name, item in v.items():
                yield from iter_keys(item, f"{full}.{name}")
        elif _is_table_list(v):
            yield from iter_keys(v[0], full + "[]")
        else:
            yield full, v, comments.get(f.name, "")


def markdown_table(obj: Any) -> str:
    rows = ["| key | default | meaning |", "|---|---|---|"]
    for key, default, comment in iter_keys(obj):
        rows.append(f"| `{key}` | `{toml_value(default)}` | {comment.replace('|', '/')} |")
    return "\n".join(rows) + "\n"
