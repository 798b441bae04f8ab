"""A loaded scene written back as TOML that renders the same image, bit for bit.

The validated model is dumped (the fields the source set, or every field with ``full``),
floats by ``repr`` (:mod:`spectral.scene.toml_writer`), so reading the text back gives the
same model. The files a scene names (meshes, image textures, a background image) resolved
against the scene's own folder; the export names them so that they resolve where the TOML
goes: relative to the folder of ``dest`` when it is given, else absolute (a scene piped to
``spectral render -`` resolves against the current folder, which may be anywhere).
"""

from __future__ import annotations

import os
from pathlib import Path

from spectral.scene.toml_writer import dumps


def _where(path: Path, dest: Path | None) -> str:
    full = os.path.abspath(path)
    if dest is None:
        return full
    try:
        return os.path.relpath(full, os.path.abspath(dest.parent))
    except ValueError:  # another drive (Windows): no relative path exists
        return full


def _image(table) -> dict | None:
    tex = table.get("texture") if isinstance(table, dict) else None
    return tex if isinstance(tex, dict) and tex.get("type") == "image" else None


def _file_tables(data: dict):
    """Every table of ``data`` (a dumped scene) holding a ``file`` that names a file."""
    for obj in data.get("objects", []):
        if obj.get("type") == "mesh":
            yield obj
        if (tex := _image(obj.get("material"))) is not None:
            yield tex
    for mat in data.get("materials", {}).values():
        if (tex := _image(mat)) is not None:
            yield tex
    bg = data.get("render", {}).get("background", {})
    if bg.get("type") == "image" and bg.get("file"):
        yield bg


def _type_first(v):
    """Tables with their ``type`` key first, as people write them."""
    if isinstance(v, dict):
        out = {"type": v["type"]} if "type" in v else {}
        out.update((k, _type_first(x)) for k, x in v.items() if k != "type")
        return out
    if isinstance(v, list):
        return [_type_first(x) for x in v]
    return v


def export_data(scene, dest: str | Path | None = None, *, full: bool = False) -> dict:
    """The dict of ``scene`` (a LoadedScene) with its file paths valid at ``dest``."""
    data = _type_first(scene.model.model_dump(exclude_unset=not full, exclude_none=True))
    target = None if dest is None else Path(dest)
    for table in _file_tables(data):
        table["file"] = _where(scene.resolve(table["file"]), target)
    return data


def export_toml(scene, dest: str | Path | None = None, *, full: bool = False) -> str:
    """``scene`` as TOML text that loads to the same model and renders the same image.

    ``dest`` is where the text will be written (file paths in it are made relative to its
    folder); ``None``: paths are absolute. ``full`` writes every field, defaults included.
    """
    name = " ".join(f"{scene.model.scene.name or scene.source}: exported by `spectral "
                    f"export` from {scene.source}".split())  # one comment line
    head = f"# {name}\n\n"
    return head + dumps(export_data(scene, dest, full=full))
