"""Write a scene dict as TOML that reads back to the same values, floats bit for bit.

Python's ``repr`` of a float is the shortest decimal that rounds back to the same double,
and TOML readers parse decimals correctly rounded, so a written scene renders the same
image as the dict it came from. Tables become ``[section]`` headers, lists of tables
``[[lights]]`` / ``[[objects]]``, anything nested inside those an inline table.
"""

from __future__ import annotations

import json
import math
import re

_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def _key(k: str) -> str:
    return k if _BARE_KEY.match(k) else json.dumps(k, ensure_ascii=False)


def value(v) -> str:
    """One TOML value: floats by repr (exact), strings escaped, lists, inline tables."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):  # the model refuses nan; a raw dict may still hold one
            return "nan"
        if math.isinf(v):  # a flat lens face
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)  # TOML basic strings escape as JSON does
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"cannot write {type(v).__name__} {v!r} as TOML")


def _is_table_list(v) -> bool:
    return isinstance(v, (list, tuple)) and bool(v) and all(isinstance(x, dict) for x in v)


def _table(lines: list[str], path: str, table: dict) -> None:
    plain = {k: v for k, v in table.items() if not isinstance(v, dict)
             and not _is_table_list(v)}
    if plain or not path:
        if path:
            lines.append(f"[{path}]")
        lines += [f"{_key(k)} = {value(v)}" for k, v in plain.items()]
        lines.append("")
    for k, v in table.items():
        sub = f"{path}.{_key(k)}" if path else _key(k)
        if isinstance(v, dict):
            _table(lines, sub, v)
        elif _is_table_list(v):
            for item in v:
                lines.append(f"[[{sub}]]")
                lines += [f"{_key(a)} = {value(b)}" for a, b in item.items()]
                lines.append("")


def dumps(data: dict) -> str:
    """``data`` (a scene's dict) as TOML text."""
    lines: list[str] = []
    _table(lines, "", data)
    while lines and not lines[0]:
        lines.pop(0)
    return "\n".join(lines).rstrip() + "\n"
