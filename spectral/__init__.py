"""spectral: a spectral ray tracer in Warp kernels.

Public API (imported lazily, so ``import spectral`` is cheap and does not start Warp):

- :func:`load_scene` — a scene from a TOML file, a built-in name or a dict;
- :func:`render` — what the scene says: backward (Whitted) and forward (light) tracing to
  an XYZ film, with keyword overrides;
- :func:`raster` — flat, Gouraud and Phong shading of triangle meshes;
- :func:`trace_path`, :func:`trace_paths` — the events of single rays, for optics checks.

Code map: the ground floor that every package may import (``errors``, ``limits``,
``output``, ``integrators``), ``physics`` (numpy reference optics, dispersion, glasses,
spectra, colour), ``scene`` (the model, loading, built-ins), ``geometry`` (camera, meshes,
shapes), ``device`` (Warp set-up, packing), ``render`` (checks, plan, frames, film,
executors, the driver, checkpoints, animations), ``raster``, ``optics_bench``, ``bench``,
``cli``; the kernels are the ``kernels`` package.
"""

from __future__ import annotations

import importlib

from spectral.errors import OutputError, ParameterError, SceneError, UserError

__all__ = ["load_scene", "render", "raster", "trace_path", "trace_paths", "UserError",
           "SceneError", "ParameterError", "OutputError"]

_LAZY = {
    "load_scene": ("spectral.scene", "load_scene"),
    "render": ("spectral.render", "render"),
    "raster": ("spectral.raster", "raster"),
    "trace_path": ("spectral.optics_bench", "trace_path"),
    "trace_paths": ("spectral.optics_bench", "trace_paths"),
}


def __getattr__(name: str):
    if name in _LAZY:
        mod, attr = _LAZY[name]
        return getattr(importlib.import_module(mod), attr)
    raise AttributeError(f"module 'spectral' has no attribute {name!r}")
