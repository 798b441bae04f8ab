"""Scenes: the pydantic model (declared once), loading and the built-in scenes.

:func:`load_scene` takes a TOML path, a built-in scene's name or a dict and returns a
validated :class:`LoadedScene`; every mistake is a :class:`~spectral.errors.SceneError` of
one line naming the file, the field and the value.
"""

from spectral.scene.loading import (LoadedScene, json_schema, load_scene, parse_scene,
                                    read_scene_data, summary)
from spectral.scene.materials import (CheckerTexture, ImageTexture, Material, SpectrumTable)
from spectral.scene.model import (AreaLight, Background, BeamLight, Box, Camera,
                                  DirectionalLight, Halfspace, Lens, MeshObject, Plane,
                                  PointLight, Prism,
                                  Render, Scene, Sphere, SpotLight, Transform)
from spectral.scene.types import SceneWarning

__all__ = ["LoadedScene", "load_scene", "parse_scene", "read_scene_data", "json_schema",
           "summary", "Scene", "SceneWarning", "Material", "SpectrumTable", "CheckerTexture",
           "ImageTexture", "Camera", "Render", "Background", "Transform", "Sphere", "Plane",
           "Box", "Prism", "Lens", "Halfspace", "MeshObject", "PointLight", "SpotLight", "DirectionalLight",
           "AreaLight", "BeamLight"]
