"""Loading scenes: TOML files, standard input, TOML text, built-in names and dicts, validated
into a :class:`LoadedScene`, which :meth:`LoadedScene.replace` copies with changes.

Every validation error becomes one line naming the source, the field and the value; a valid
scene that is probably a mistake gives a :class:`~spectral.scene.SceneWarning` naming it.
"""

from __future__ import annotations

import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from pydantic import ValidationError

from spectral.errors import SceneError
from spectral.scene import builtin
from spectral.scene.checks import check_files as _check_files
from spectral.scene.checks import warn_scene
from spectral.scene.edit import apply_changes, merge
from spectral.scene.locations import field_path, message, pick
from spectral.scene.model import Scene
from spectral.scene.schema import json_schema

__all__ = ["LoadedScene", "load_scene", "parse_scene", "read_scene_data", "json_schema",
           "summary"]

STDIN = "-"


@dataclass(frozen=True)
class LoadedScene:
    """A validated scene plus where it came from (relative paths resolve against ``base_dir``)."""

    model: Scene
    source: str
    base_dir: Path

    def resolve(self, file: str) -> Path:
        p = Path(file).expanduser()
        return p if p.is_absolute() else self.base_dir / p

    def replace(self, changes: Mapping[str, Any] | None = None, /,
                **fields: Any) -> "LoadedScene":
        """A copy with changes at dotted field paths, validated as a file is.

        ``changes`` maps paths to values: ``{"materials.glass.ior": 1.6, "render.spp": 64,
        "objects.0.radius": 0.5}`` (list entries by index; ``objects[0].radius`` is the same
        path). Keywords are paths too, ``__`` for the dots: ``replace(render__spp=64)``;
        ``replace(render={"spp": 64})`` merges into the table. A dict merges into a table,
        anything else replaces the value. Relative files still resolve against
        ``base_dir``.

        Raises
        ------
        SceneError
            One line naming the source and the path, as a file's error does.
        """
        merged = dict(changes or {})
        merged.update({k.replace("__", "."): v for k, v in fields.items()})
        data = apply_changes(self.model.model_dump(exclude_unset=True), merged, self.source)
        return parse_scene(data, self.source, self.base_dir)

    def __getattr__(self, item):
        # Forward scene fields (camera, render, ...) to the model; never the dataclass's own
        # fields or dunders, which an unpickler looks up before they exist.
        if item.startswith("__") or item in ("model", "source", "base_dir"):
            raise AttributeError(item)
        return getattr(self.model, item)


def parse_scene(data: dict, source: str = "<dict>", base_dir: Path | None = None,
                check_files: bool = True, warn: bool = True) -> LoadedScene:
    """Validate a scene dict (the TOML's shape) into a :class:`LoadedScene`.

    ``warn`` issues the scene's :class:`~spectral.scene.SceneWarning` lines (no objects,
    nothing that gives light, a material that reflects more than it receives).

    Raises
    ------
    SceneError
        One line: ``source: field.path: what is wrong (got value)``.
    """
    base = Path(base_dir) if base_dir is not None else Path.cwd()
    try:
        model = Scene.model_validate(data)
    except ValidationError as exc:
        e = pick(exc.errors())
        field = field_path(e["loc"])
        if e["type"] == "union_tag_invalid":
            field += "." + str(e.get("ctx", {}).get("discriminator", "type")).strip("'")
        raise SceneError(message(e), source=source, field=field) from None
    bad = model.unknown_material()
    if bad is not None:
        known = ", ".join(sorted(model.materials)) or "none defined"
        raise SceneError(f"unknown material {bad[1]!r} (known: {known})", source=source,
                         field=f"objects[{bad[0]}].material")
    loaded = LoadedScene(model, source, base)
    if check_files:
        _check_files(loaded)
    if warn:
        warn_scene(loaded)
    return loaded


def load_scene(source: str | Path | dict, overrides: dict | None = None) -> LoadedScene:
    """Load a scene from a dict, a TOML file, a built-in scene's name, TOML text or stdin.

    ``source`` is one of:

    - a dict of the TOML's shape (relative files resolve against the current folder);
    - a path (``str`` or :class:`~pathlib.Path`) of a TOML file (relative files in it
      resolve against the file's folder);
    - ``"-"``: TOML read from standard input (relative files: the current folder);
    - a string that is not an existing file and contains a newline or ``=``: TOML text
      itself (relative files: the current folder);
    - otherwise the name of a built-in scene (``spectral scenes`` lists them).

    ``overrides`` is merged into the top-level tables (e.g. ``{"render": {"spp": 64}}``)
    before validation, so the result is validated as a whole.
    """
    if isinstance(source, dict):
        data, name, base = source, "<dict>", Path.cwd()
    else:
        data, name, base = read_scene_data(source)
    if overrides:
        data = merge(data, overrides)
    return parse_scene(data, name, base)


def read_scene_data(source: str | Path) -> tuple[dict, str, Path]:
    """The raw dict of a scene, its source's name and the folder relative files resolve
    against, from a TOML file, ``"-"`` (standard input), TOML text or a built-in name (as
    :func:`load_scene` reads ``source``)."""
    if isinstance(source, Path):
        return _read_file(source.expanduser())
    text = str(source)
    if text == STDIN:
        return _parse(_stdin_bytes(), "<stdin>"), "<stdin>", Path.cwd()
    path = Path(text).expanduser()
    if _exists(path):
        return _read_file(path)
    if "\n" not in text and path.suffix.lower() == ".toml":
        raise SceneError("no such file", source=text)
    if "\n" in text or "=" in text:
        return _parse(text.encode("utf-8"), "<string>"), "<string>", Path.cwd()
    found = builtin.find(text)
    if found is None:
        raise SceneError(f"no such file or built-in scene (built-ins: "
                         f"{', '.join(builtin.names())})", source=text)
    return _read_file(found)


def _exists(path: Path) -> bool:
    try:
        return path.exists()
    except (OSError, ValueError):  # a name too long, or with a NUL: not a file
        return False


def _read_file(path: Path) -> tuple[dict, str, Path]:
    if path.is_dir():
        raise SceneError("is a folder, not a scene file", source=str(path))
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise SceneError("no such file", source=str(path)) from None
    except OSError as exc:
        raise SceneError(f"cannot read: {exc.strerror or exc}", source=str(path)) from None
    return _parse(raw, str(path)), str(path), path.parent


def _stdin_bytes() -> bytes:
    stream = sys.stdin
    if stream is None or stream.isatty():
        raise SceneError("standard input is a terminal: pipe a scene in "
                         "(spectral export NAME | spectral render - ...)", source="<stdin>")
    buffer = getattr(stream, "buffer", None)
    return buffer.read() if buffer is not None else stream.read().encode("utf-8")


def _parse(raw: bytes, name: str) -> dict:
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise SceneError(f"not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset "
                         f"{exc.start})", source=name) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"not valid TOML: {exc}", source=name) from None


def summary(scene: LoadedScene) -> str:
    """A short human summary of a validated scene."""
    m = scene.model
    cam = m.camera
    r = m.render
    lines = [f"scene    {m.scene.name or scene.source}"
             + (f" - {m.scene.description}" if m.scene.description else ""),
             f"camera   {cam.type} eye={cam.eye} look_at={cam.look_at} fov={cam.fov_deg}°",
             f"render   {r.width}x{r.height} spp={r.spp} depth={r.max_depth} "
             f"integrator={r.integrator}",
             f"lights   {len(m.lights)}: " + ", ".join(l.type for l in m.lights),
             f"objects  {len(m.objects)}: " + ", ".join(
                 o.type + (f"({o.material})" if isinstance(o.material, str) else "")
                 for o in m.objects),
             f"materials {len(m.materials)}: " + ", ".join(sorted(m.materials))]
    return "\n".join(lines)
