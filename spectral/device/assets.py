"""The files a scene names (meshes, texture and background images), read exactly as a render
reads them, so ``spectral validate`` refuses what ``render`` would refuse, with the same line.

:func:`read_image` is the one reader of texture images (:mod:`spectral.device.pack` packs its
result); :func:`check_assets` loads every mesh (:func:`spectral.geometry.meshes.load_mesh`)
and reads every image of a scene, naming the file and the field of a bad one.
"""

from __future__ import annotations

import imageio.v3 as iio
import numpy as np

from spectral.errors import SceneError
from spectral.geometry.meshes import load_mesh
from spectral.scene import ImageTexture, LoadedScene, MeshObject

IMAGE_FORMATS = "PNG or JPEG"


def read_image(loaded: LoadedScene, path_str: str, field: str) -> np.ndarray:
    """The image ``path_str`` (relative to the scene) as linear sRGB texels, (H, W, 3)
    float64; a missing or unreadable file is one :class:`SceneError` line."""
    path = loaded.resolve(path_str)
    where = {"source": loaded.source, "field": field}
    if not path.is_file():
        raise SceneError(f"image file not found: {path}", **where)
    try:
        img = np.asarray(iio.imread(path), dtype=np.float64)
    except Exception as exc:  # imageio raises many types, with multi-line plugin advice
        reason = getattr(exc, "strerror", None) or f"not an image ({IMAGE_FORMATS}) it can read"
        raise SceneError(f"cannot read image {path}: {reason}", **where) from None
    if img.ndim not in (2, 3) or img.size == 0:
        raise SceneError(f"cannot read image {path}: not a 2-D image", **where)
    if img.ndim == 2:
        img = np.repeat(img[..., None], 3, axis=2)
    if img.shape[2] < 3:
        img = np.repeat(img[..., :1], 3, axis=2)   # grey + alpha
    img = img[..., :3] / (255.0 if img.max() > 1.0 else 1.0)
    from spectral.physics.colour import decode_srgb  # colour-science: loaded when needed

    return decode_srgb(np.clip(img, 0, 1))


def image_fields(loaded: LoadedScene) -> list[tuple[str, str]]:
    """(file, field) of every image a render reads: the textures of the materials objects
    use (a material no object uses is not packed), then the background."""
    m = loaded.model
    out, seen = [], set()
    for i, obj in enumerate(m.objects):
        if isinstance(obj.material, str):
            if obj.material in seen or obj.material not in m.materials:
                continue
            seen.add(obj.material)
            mat, field = m.materials[obj.material], f"materials.{obj.material}"
        else:
            mat, field = obj.material, f"objects[{i}].material"
        if isinstance(getattr(mat, "texture", None), ImageTexture):
            out.append((mat.texture.file, f"{field}.texture.file"))
    bg = m.render.background
    if bg.type == "image" and bg.file:
        out.append((bg.file, "render.background.file"))
    return out


def check_assets(loaded: LoadedScene) -> None:
    """Load every mesh and read every image of the scene as a render does (raises the
    render's :class:`~spectral.errors.UserError` for the first bad one)."""
    for i, obj in enumerate(loaded.model.objects):
        if isinstance(obj, MeshObject):
            load_mesh(loaded.resolve(obj.file), source=loaded.source,
                      field=f"objects[{i}].file")
    for file, field in image_fields(loaded):
        read_image(loaded, file, field)
