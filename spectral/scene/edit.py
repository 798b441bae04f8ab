"""Changes to a scene's data at dotted paths: ``{"materials.glass.ior": 1.6,
"objects.0.radius": 0.5}`` (``objects[0].radius``, the form errors print, is the same path).

A dict given for a table is merged into it key by key (as ``load_scene``'s overrides are);
any other value, lists included, replaces what was there. Tables on the way that do not
exist yet are created (a new material: ``{"materials.red": {"albedo": 0.5}}``).
"""

from __future__ import annotations

import re
from typing import Any, Mapping

from spectral.errors import SceneError

_INDEX = re.compile(r"\[(-?\d+)\]")


def thaw(value: Any) -> Any:
    """A deep copy with tuples as lists (so an index can be set) and dicts as dicts."""
    if isinstance(value, dict):
        return {k: thaw(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [thaw(v) for v in value]
    return value


def merge(old: Any, new: Any) -> Any:
    """``new`` merged into ``old``: tables key by key, anything else replaced."""
    if isinstance(old, dict) and isinstance(new, dict):
        out = dict(old)
        for k, v in new.items():
            out[k] = merge(out.get(k), v)
        return out
    return thaw(new)


def _shown(parts: list[str]) -> str:
    out = ""
    for p in parts:
        out += f"[{p}]" if re.fullmatch(r"-?\d+", p) else ("." if out else "") + p
    return out


def _index(node: list, part: str, parts: list[str], source: str) -> int:
    try:
        i = int(part)
    except ValueError:
        raise SceneError(f"a list takes an index, not {part!r}", source=source,
                         field=_shown(parts[:-1])) from None
    if not -len(node) <= i < len(node):
        raise SceneError(f"no such entry (the list has {len(node)})", source=source,
                         field=_shown(parts))
    return i


def set_path(data: dict, path: str, value: Any, source: str = "<changes>") -> None:
    """Set (or merge into) ``data`` at the dotted ``path``, in place."""
    parts = [p for p in _INDEX.sub(r".\1", path).split(".")]
    if not path or any(p == "" for p in parts):
        raise SceneError(f"not a field path: {path!r}", source=source)
    node: Any = data
    for k, part in enumerate(parts):
        last = k == len(parts) - 1
        if isinstance(node, list):
            i = _index(node, part, parts[:k + 1], source)
            if last:
                node[i] = merge(node[i], value)
            node = node[i]
        elif isinstance(node, dict):
            if last:
                node[part] = merge(node.get(part), value)
            elif node.get(part) is None:
                node[part] = {}
            node = node[part]
        else:
            raise SceneError(f"is {node!r}, not a table or a list", source=source,
                             field=_shown(parts[:k]))


def apply_changes(data: dict, changes: Mapping[str, Any], source: str = "<changes>") -> dict:
    """A copy of ``data`` with each ``path: value`` of ``changes`` set, in order."""
    out = thaw(data)
    for path, value in changes.items():
        set_path(out, str(path), value, source)
    return out
