"""Loading scenes: TOML files, built-in names and dicts, validated into a :class:`LoadedScene`.

Every validation error becomes one line naming the source, the field and the value.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

from pydantic import ValidationError

from spectral.errors import SceneError
from spectral.scene import builtin
from spectral.scene.materials import ImageTexture
from spectral.scene.model import MeshObject, Scene


@dataclass(frozen=True)
class LoadedScene:
    """A validated scene plus where it came from (relative paths resolve against ``base_dir``)."""

    model: Scene
    source: str
    base_dir: Path

    def resolve(self, file: str) -> Path:
        p = Path(file).expanduser()
        return p if p.is_absolute() else self.base_dir / p

    def __getattr__(self, item):
        # Forward scene fields (camera, render, ...) to the model; never the dataclass's own
        # fields or dunders, which an unpickler looks up before they exist.
        if item.startswith("__") or item in ("model", "source", "base_dir"):
            raise AttributeError(item)
        return getattr(self.model, item)


def _loc_to_str(loc: tuple) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif part in _TAGS or part.startswith(("function-", "literal[", "float", "str",
                                                "constrained-", "bool", "json-or-python",
                                                "dict[", "tuple[", "list[", "int",
                                                "SpectrumTable", "lax-or-strict")):
            continue
        else:
            out += ("." if out else "") + part
    return out


_TAGS = {"sphere", "plane", "box", "prism", "lens", "halfspace", "mesh", "point", "spot",
         "directional",
         "area", "beam", "checker", "image"}


def _message(err: dict) -> str:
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


def _pick(errors: list[dict]) -> dict:
    # A union reports one error per alternative. The useful one is the alternative whose
    # type matched the input but whose value did not; then the most specific (deepest).
    return max(errors, key=lambda e: (not _is_type_mismatch(e), len(e["loc"])))


def parse_scene(data: dict, source: str = "<dict>", base_dir: Path | None = None,
                check_files: bool = True) -> LoadedScene:
    """Validate a scene dict (the TOML's shape) into a :class:`LoadedScene`.

    Raises
    ------
    SceneError
        One line: ``source: field.path: what is wrong (got value)``.
    """
    base = Path(base_dir) if base_dir is not None else Path.cwd()
    try:
        model = Scene.model_validate(data)
    except ValidationError as exc:
        errs = exc.errors()
        first = errs[0]
        same = [e for e in errs if e["loc"][:2] == first["loc"][:2]]
        e = _pick(same)
        field = _loc_to_str(e["loc"])
        if e["type"] == "union_tag_invalid":
            field += "." + str(e.get("ctx", {}).get("discriminator", "type")).strip("'")
        raise SceneError(_message(e), source=source, field=field) from None
    bad = model.unknown_material()
    if bad is not None:
        known = ", ".join(sorted(model.materials)) or "none defined"
        raise SceneError(f"unknown material {bad[1]!r} (known: {known})", source=source,
                         field=f"objects[{bad[0]}].material")
    loaded = LoadedScene(model, source, base)
    if check_files:
        _check_files(loaded)
    return loaded


def _check_files(scene: LoadedScene) -> None:
    def need(path: str, field: str) -> None:
        p = scene.resolve(path)
        if not p.is_file():
            raise SceneError(f"file not found: {p}", source=scene.source, field=field)

    for i, obj in enumerate(scene.model.objects):
        if isinstance(obj, MeshObject):
            need(obj.file, f"objects[{i}].file")
    for name, mat in scene.model.materials.items():
        if isinstance(mat.texture, ImageTexture):
            need(mat.texture.file, f"materials.{name}.texture.file")
    bg = scene.model.render.background
    if bg.type == "image" and bg.file:
        need(bg.file, "render.background.file")


def load_scene(source: str | Path | dict, overrides: dict | None = None) -> LoadedScene:
    """Load a scene from a TOML path, a built-in scene name, or a dict.

    ``overrides`` is merged into the top-level tables (e.g. ``{"render": {"spp": 64}}``)
    before validation, so the result is validated as a whole.
    """
    if isinstance(source, dict):
        data, name, base = source, "<dict>", Path.cwd()
    else:
        data, name, base = read_scene_data(source)
    if overrides:
        data = _merge(data, overrides)
    return parse_scene(data, name, base)


def read_scene_data(source: str | Path) -> tuple[dict, str, Path]:
    """Read the raw dict of a TOML file or a built-in scene (by name)."""
    text = str(source)
    path = Path(text).expanduser()
    if path.suffix.lower() != ".toml" and not path.exists():
        found = builtin.find(text)
        if found is None:
            raise SceneError(f"no such file or built-in scene (built-ins: "
                             f"{', '.join(builtin.names())})", source=text)
        path = found
    if not path.is_file():
        raise SceneError("no such file", source=str(path))
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"not valid TOML: {exc}", source=str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneError(f"cannot read: {exc}", source=str(path)) from None
    return data, str(path), path.parent


def _merge(base: dict, extra: dict) -> dict:
    out = dict(base)
    for k, v in extra.items():
        out[k] = _merge(out.get(k, {}), v) if isinstance(v, dict) and isinstance(
            out.get(k), dict) else v
    return out


def json_schema() -> dict:
    """The JSON Schema of the scene format (what ``spectral schema`` prints)."""
    schema = Scene.model_json_schema()
    schema["title"] = "spectral scene"
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    return schema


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
