"""The built-in scenes: the ``*.toml`` files of the ``scenes`` package, found by name.

They are package data reached through :mod:`importlib.resources`, so they are found the same
from a checkout and from an installed wheel; no code of that package is run.
"""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path

PACKAGE = "scenes"


def folder() -> Path:
    """The folder the built-in scenes (and the meshes they name) live in."""
    return Path(str(resources.files(PACKAGE)))


def names() -> list[str]:
    """Names of all built-in scenes, sorted."""
    return sorted(p.name[:-5] for p in resources.files(PACKAGE).iterdir()
                  if p.name.endswith(".toml"))


def find(name: str) -> Path | None:
    """The TOML file of built-in scene ``name``; ``None`` if there is none."""
    p = folder() / f"{name}.toml"
    return p if name and "/" not in name and p.is_file() else None


def description(name: str) -> str:
    """The one-line description a built-in scene declares in ``[scene] description``."""
    path = find(name)
    if path is None:
        return ""
    return tomllib.loads(path.read_text(encoding="utf-8")).get("scene", {}).get(
        "description", "")
