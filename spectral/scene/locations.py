"""Pydantic's validation errors as one line: the field's path and what is wrong with it.

A pydantic error location mixes field names with tags naming which member of a union was
tried (``"point"`` for a point light, ``"constrained-float"``, ``"function-after[...]"``).
:func:`field_path` walks the location along the model's own types, so it drops exactly the
parts that stand at a union and keeps every field name, whatever it is called (a field
named ``point``, ``intensity`` or ``strength`` is a field, not a tag).
"""

from __future__ import annotations

import re
import types
from typing import Annotated, Any, Union, get_args, get_origin

from pydantic import BaseModel

from spectral.scene.model import Scene

_SCALAR_TAGS = {"int", "float", "str", "bool", "bytes", "none"}


def _is_union(tp: Any) -> bool:
    return get_origin(tp) in (Union, types.UnionType)


def _strip(tp: Any) -> Any:
    """Annotated[X, ...] → X; Optional[X] → X (pydantic's nullable schema adds no tag)."""
    while True:
        if get_origin(tp) is Annotated:
            tp = get_args(tp)[0]
        elif _is_union(tp) and len(args := [a for a in get_args(tp)
                                            if a is not type(None)]) == 1:
            tp = args[0]
        else:
            return tp


def _is_model(tp: Any) -> bool:
    return isinstance(tp, type) and issubclass(tp, BaseModel)


def _member(tp: Any, tag: str) -> Any:
    """The member of union ``tp`` that a location's tag names: by its discriminator value,
    its class name, or its container kind; None for a scalar (nothing follows it)."""
    for m in (_strip(a) for a in get_args(tp) if a is not type(None)):
        if _is_model(m):
            kind = m.model_fields.get("type")
            if (kind is not None and tag in get_args(kind.annotation)) or re.search(
                    rf"\b{m.__name__}\b", tag):
                return m
        elif get_origin(m) is not None and tag.startswith(get_origin(m).__name__ + "["):
            return m
    return None


def _item(tp: Any, index: int) -> Any:
    args = get_args(tp)
    if get_origin(tp) is list and args:
        return args[0]
    if get_origin(tp) is tuple and args:
        return args[0] if len(args) == 2 and args[1] is Ellipsis else args[min(index,
                                                                             len(args) - 1)]
    return None


def _child(tp: Any, key: str) -> Any:
    if _is_model(tp):
        field = tp.model_fields.get(key)
        return None if field is None else field.annotation
    if get_origin(tp) is dict:
        return get_args(tp)[1]
    return None


def field_path(loc: tuple, root: type[BaseModel] = Scene) -> str:
    """``('lights', 0, 'point', 'intensity')`` → ``lights[0].intensity``: the location of an
    error in ``root`` with the union tags left out."""
    out, tp = "", root
    for part in loc:
        tp = None if tp is None else _strip(tp)
        if _is_union(tp):  # a union stands here: this part is its member's tag
            tp = _member(tp, str(part))
            continue
        if isinstance(part, int):
            out += f"[{part}]"
            tp = _item(tp, part)
            continue
        if tp is None and (not part.isidentifier() or part in _SCALAR_TAGS):
            continue  # below an untyped value (Any): only tag-shaped parts are dropped
        out += ("." if out else "") + part
        tp = _child(tp, part)
    return out


def message(err: dict) -> str:
    """What is wrong, with the value given."""
    kind, msg = err["type"], err["msg"]
    value = err.get("input")
    if kind == "extra_forbidden":
        return f"unknown key (value {value!r})"
    if kind == "missing":
        return "missing required field"
    if kind == "union_tag_invalid":
        ctx = err.get("ctx", {})
        return f"unknown type {ctx.get('tag')!r} (expected one of {ctx.get('expected_tags')})"
    msg = msg.removeprefix("Value error, ")
    shown = repr(value) if not isinstance(value, dict) else "{...}"
    return f"{msg} (got {shown})"


def _is_type_mismatch(err: dict) -> bool:
    t = err["type"]
    return t.endswith(("_type", "_parsing")) or t in ("literal_error", "is_instance_of")


def pick(errors: list[dict]) -> dict:
    """The error to show of the first field's: a union reports one per member, and the
    useful one is the member whose type matched but whose value did not; then the deepest."""
    first = errors[0]
    same = [e for e in errors if e["loc"][:2] == first["loc"][:2]]
    return max(same, key=lambda e: (not _is_type_mismatch(e), len(e["loc"])))
