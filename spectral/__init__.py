"""spectral: a spectral ray tracer in Warp kernels.

Public API (imported lazily, so ``import spectral`` is cheap and does not start Warp):

- :func:`load_scene` — a scene from a TOML file, a built-in name or a dict;
- :func:`render` — backward (Whitted) and forward (light) tracing to an XYZ film;
- :func:`raster` — flat, Gouraud and Phong shading of triangle meshes;
- :func:`trace_path` — the events of one ray, for optics checks.
"""

from __future__ import annotations

from spectral.errors import SceneError, UserError

__all__ = ["load_scene", "render", "raster", "trace_path", "UserError", "SceneError"]

_LAZY = {
    "load_scene": ("spectral.scene", "load_scene"),
    "render": ("spectral.render_trace", "render"),
    "raster": ("spectral.render_raster", "raster"),
    "trace_path": ("spectral.bench_optics", "trace_path"),
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        mod, attr = _LAZY[name]
        return getattr(importlib.import_module(mod), attr)
    raise AttributeError(f"module 'spectral' has no attribute {name!r}")
