"""Scenes: the pydantic model (declared once, described), loading, export and the built-ins.

:func:`load_scene` takes a TOML path, a built-in scene's name, TOML text, ``"-"`` (standard
input) or a dict and returns a validated :class:`LoadedScene`; every mistake is a
:class:`~spectral.errors.SceneError` of one line naming the file, the field and the value.
:meth:`LoadedScene.replace` copies a scene with changes at dotted paths;
:func:`export_toml` writes a scene as TOML that renders the same image.
"""

from spectral.scene.export import export_toml
from spectral.scene.loading import (LoadedScene, load_scene, parse_scene, read_scene_data,
                                    summary)
from spectral.scene.materials import (CheckerTexture, ImageTexture, Material, SpectrumTable)
from spectral.scene.model import (AreaLight, Background, BeamLight, Box, Camera,
                                  DirectionalLight, Halfspace, Lens, MeshObject, Plane,
                                  PointLight, Prism, Render, Scene, Sphere, SpotLight,
                                  Transform)
from spectral.scene.schema import json_schema
from spectral.scene.types import SceneWarning

__all__ = ["LoadedScene", "load_scene", "export_toml", "parse_scene", "read_scene_data",
           "json_schema", "summary", "Scene", "SceneWarning", "Material", "SpectrumTable",
           "CheckerTexture", "ImageTexture", "Camera", "Render", "Background", "Transform",
           "Sphere", "Plane", "Box", "Prism", "Lens", "Halfspace", "MeshObject", "PointLight",
           "SpotLight", "DirectionalLight", "AreaLight", "BeamLight"]
