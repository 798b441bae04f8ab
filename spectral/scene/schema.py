"""The JSON Schema of the scene format (what ``spectral schema`` prints).

Each property's ``description`` is the field's meaning (declared once, on the model) with
its unit and its range added here from the field's own ``unit`` and numeric bounds, so the
words cannot drift from what validation enforces.
"""

from __future__ import annotations

import copy

from spectral.scene.model import Scene

_BOUNDS = (("exclusiveMinimum", ">"), ("minimum", "≥"), ("exclusiveMaximum", "<"),
           ("maximum", "≤"))


def raw_schema() -> dict:
    """Pydantic's schema of :class:`~spectral.scene.model.Scene`, descriptions as declared."""
    return Scene.model_json_schema()


def _fmt(x) -> str:
    return f"{x:g}" if isinstance(x, float) else str(x)


def bounds_text(prop: dict) -> str:
    """The numeric bounds of a property, its items or union members: ``> 0``, ``0 to 1``."""
    for key in ("prefixItems", "anyOf"):
        for sub in prop.get(key, []):
            if text := bounds_text(sub):
                return text
    if "items" in prop and isinstance(prop["items"], dict):
        return bounds_text(prop["items"])
    found = {key: prop[key] for key, _ in _BOUNDS if key in prop}
    lo = next(((k, v) for k, v in found.items() if "inimum" in k), None)
    hi = next(((k, v) for k, v in found.items() if "aximum" in k), None)
    if lo and hi and lo[0] == "minimum" and hi[0] == "maximum":
        return f"{_fmt(lo[1])} to {_fmt(hi[1])}"
    sign = dict(_BOUNDS)
    return ", ".join(f"{sign[b[0]]} {_fmt(b[1])}" for b in (lo, hi) if b)


def _annotate(props: dict) -> None:
    for prop in props.values():
        if "description" not in prop:
            continue
        extra = []
        if prop.get("unit"):
            extra.append(f"Unit: {prop['unit']}.")
        if text := bounds_text(prop):
            extra.append(f"Range: {text}.")
        if extra:
            prop["description"] = " ".join([prop["description"], *extra])


def json_schema() -> dict:
    """The JSON Schema of the scene format, each property described with unit and range."""
    schema = copy.deepcopy(raw_schema())
    _annotate(schema.get("properties", {}))
    for sub in schema.get("$defs", {}).values():
        _annotate(sub.get("properties", {}))
    schema["title"] = "spectral scene"
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    return schema
