"""What a valid scene may still get wrong: files it names that are missing (an error), and
scenes that are valid but probably not meant (a :class:`SceneWarning`, one line naming the
file): no objects, nothing that gives light, a material that gives out more than it gets.
"""

from __future__ import annotations

import warnings

from spectral.errors import SceneError
from spectral.scene.materials import ImageTexture
from spectral.scene.model import MeshObject
from spectral.scene.types import SceneWarning


def check_files(scene) -> None:
    """Every mesh, texture and background image ``scene`` (a LoadedScene) names exists."""
    def need(path: str, field: str) -> None:
        p = scene.resolve(path)
        if not p.is_file():
            raise SceneError(f"file not found: {p}", source=scene.source, field=field)

    for i, obj in enumerate(scene.model.objects):
        if isinstance(obj, MeshObject):
            need(obj.file, f"objects[{i}].file")
    for path, mat in materials(scene.model):
        if isinstance(mat.texture, ImageTexture):
            need(mat.texture.file, f"{path}.texture.file")
    bg = scene.model.render.background
    if bg.type == "image" and bg.file:
        need(bg.file, "render.background.file")


def materials(model):
    """(field path, material) of every material: the named ones, then the inline ones."""
    for name, mat in model.materials.items():
        yield f"materials.{name}", mat
    for i, obj in enumerate(model.objects):
        if not isinstance(obj.material, str):
            yield f"objects[{i}].material", obj.material


def _gives_light(model) -> bool:
    """Anything that can make a pixel non-black: a light, an emitting surface, a background
    or an ambient term that some surface reflects."""
    r = model.render
    emits = any(model.material_of(o).emission is not None
                and model.material_of(o).emission_radiance > 0 for o in model.objects)
    ambient = r.ambient > 0 and any(model.material_of(o).ka > 0 for o in model.objects)
    background = r.background.type != "black" and r.background.radiance > 0
    return bool(model.lights) or emits or ambient or background


def scene_warnings(model) -> list[str]:
    """The warnings a scene deserves, each a line without the file's name."""
    out = []
    if not model.objects:
        out.append("the scene has no objects")
    if not _gives_light(model):
        out.append("nothing gives light (no lights, no emitting material, no ambient term, "
                   "a black background): the image will be black")
    for path, mat in materials(model):
        total = mat.energy_total()
        if total > 1.0 + 1e-9:
            out.append(f"{path}: kd·π + ks + kr + kt + retro = {total:.3f} > 1: the surface "
                       "reflects more light than it receives")
    return out


def warn_scene(scene) -> None:
    """Issue each of :func:`scene_warnings` as a SceneWarning naming the scene's source."""
    for line in scene_warnings(scene.model):
        warnings.warn(f"{scene.source}: {line}", SceneWarning, stacklevel=3)
