"""The rasterizer: flat, Gouraud and Phong shading of triangle meshes and scenes.

- :mod:`spectral.raster.setup` — inputs (materials, lights, geometry) and scene conversion;
- :mod:`spectral.raster.rasterizer` — :class:`Rasterizer` and the front door :func:`raster`;
- :mod:`spectral.raster.clipping` — near-plane and guard-band clipping in clip space;
- :mod:`spectral.raster.packing` — the mesh and lights in the kernels' structs;
- :mod:`spectral.raster.result` — :class:`RasterResult`, sRGB encoding and PNG output.

``spectral.raster(mesh, ...)`` calls :func:`raster`: this package is callable (see the end).
"""

import sys
import types

from spectral.raster.clipping import clip_polygons
from spectral.raster.packing import locality_order
from spectral.raster.rasterizer import Rasterizer, raster
from spectral.raster.result import RasterResult, save_png, to_srgb8
from spectral.raster.setup import (RasterGeometry, RasterLight, RasterMaterial, RasterSetup,
                                   RasterWarning, default_camera, default_lights,
                                   geometry_from_meshes, setup_from_scene)

__all__ = ["raster", "Rasterizer", "RasterMaterial", "RasterLight", "RasterGeometry",
           "RasterSetup", "RasterResult", "geometry_from_meshes", "setup_from_scene",
           "default_camera", "default_lights", "save_png", "to_srgb8", "clip_polygons",
           "locality_order", "RasterWarning"]


class _CallableModule(types.ModuleType):
    """This package, callable as :func:`raster`.

    ``spectral.raster(mesh, ...)`` is the top-level API, but once any ``spectral.raster.*``
    module is imported, Python binds the package itself to ``spectral.raster``, shadowing the
    lazy function attribute of :mod:`spectral`; calling the package forwards to the function.
    """

    def __call__(self, *args, **kwargs):
        return raster(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
