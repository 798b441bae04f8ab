"""Built-in scenes, found by name: ``NAME.toml`` files here, or builder modules ``NAME.py``
whose ``build()`` returns the same dict a TOML file would give.

They are package data, so ``spectral render whitted`` works from an installed wheel.
"""

from __future__ import annotations

import importlib
import tomllib
from pathlib import Path
from typing import Callable

_HERE = Path(__file__).parent


def _builders() -> dict[str, str]:
    return {p.stem.replace("_", "-"): p.stem for p in _HERE.glob("*.py")
            if not p.stem.startswith("_")}


def names() -> list[str]:
    """Names of all built-in scenes, sorted."""
    toml = {p.stem for p in _HERE.glob("*.toml")}
    return sorted(toml | set(_builders()))


def find(name: str) -> Path | Callable[[], dict] | None:
    """The TOML path, or the builder function, of a built-in scene; ``None`` if unknown."""
    p = _HERE / f"{name}.toml"
    if p.is_file():
        return p
    mod = _builders().get(name)
    if mod is not None:
        return importlib.import_module(f"scenes.{mod}").build
    return None


def description(name: str) -> str:
    """The one-line description a built-in scene declares in ``[scene] description``."""
    found = find(name)
    if found is None:
        return ""
    data = found() if callable(found) else tomllib.loads(found.read_text(encoding="utf-8"))
    return data.get("scene", {}).get("description", "")
