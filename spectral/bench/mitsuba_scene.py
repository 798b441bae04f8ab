"""Our scene model in Mitsuba 3's terms: the one place units and conventions are converted.

The mapping (a cross-check renders the same scene with both renderers, so every number is
converted here and nowhere else):

============================  ===========================================================
ours                          Mitsuba 3
============================  ===========================================================
camera ``fov_deg`` (vertical) ``perspective`` ``fov`` with ``fov_axis = "y"``
``render.filter = "box"``     ``hdrfilm`` ``rfilter = box`` (we refuse a Gaussian: the
                              filters differ)
``render.max_depth = D``      ``path`` ``max_depth = D + 2`` (ours counts scatterings and
                              lights the last point; Mitsuba counts vertices, camera first)
integrator ``path``/``light``  ``path`` / ``ptracer`` (light tracing into the camera)
``albedo`` ρ (``kd = ρ/π``)   ``diffuse`` ``reflectance = ρ·C`` (two-sided)
``kr`` (a mirror)             ``conductor`` ``material = "none"``,
                              ``specular_reflectance = kr``
``kt = 1``, ``ior = n``       ``dielectric`` ``int_ior = n``, ``ext_ior = 1``
point ``intensity`` I (W/sr)  ``point`` ``intensity = I``
area rect ``radiance`` L      ``rectangle`` + ``area`` emitter ``radiance = L`` (one-sided,
                              along u × v, as ours)
constant background L         ``constant`` emitter ``radiance = L``
spectrum ``"E"`` (unit Y)     a uniform spectrum: Y = its value in both renderers
============================  ===========================================================

Only flat spectra convert: an RGB colour becomes a spectrum by the Mallett-Yuksel basis here
and by Jakob-Hanika upsampling in Mitsuba, which differ. Anything the mapping does not cover
raises :class:`Unconvertible` naming the field, rather than converting it approximately.
"""

from __future__ import annotations

import math
from pathlib import Path
from numbers import Real

import numpy as np

from spectral.scene import AreaLight, LoadedScene, PointLight
from spectral.scene.objects import Box, MeshObject, Plane, Sphere


class Unconvertible(ValueError):
    """A scene feature the Mitsuba mapping does not cover."""


def _flat(value, field: str) -> float:
    """A flat spectrum's value: a number, "E"/"white" (1), {constant = c}, or a grey sRGB
    triple (the Mallett-Yuksel basis sums to one, so grey is flat: its linear value)."""
    if isinstance(value, Real):
        return float(value)
    if isinstance(value, (tuple, list)) and len(set(value)) == 1:
        c = float(value[0])     # display-encoded: the sRGB transfer function undone
        return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4
    if value in ("E", "white"):
        return 1.0
    c = getattr(value, "constant", None)
    if c is not None:
        return float(c)
    raise Unconvertible(f"{field}: only flat spectra convert (got {value!r})")


def _spectrum(v: float) -> dict:
    return {"type": "spectrum", "value": float(v)}


def _frame(center, ex, ey, ez) -> list[list[float]]:
    """A to_world matrix (4×4, rows) with the given axis columns and origin."""
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = ex, ey, ez, center
    return m.tolist()


def _unit(v) -> np.ndarray:
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def _bsdf(mat, field: str) -> dict:
    """A material of one kind (diffuse, mirror or clear glass) as a Mitsuba BSDF."""
    kd = mat.kd_effective
    kinds = [k for k, v in (("kd", kd), ("ks", mat.ks), ("kr", mat.kr), ("kt", mat.kt),
                            ("retro", mat.retro)) if v]
    if mat.texture is not None or mat.frost or mat.absorption_per_m is not None \
            or mat.polariser_axis is not None or not mat.fresnel:
        raise Unconvertible(f"{field}: textures, frost, absorption, polarisers and fixed "
                            "Kr/Kt splits do not convert")
    if kinds == ["kd"]:
        rho = math.pi * kd * _flat(mat.colour, f"{field}.colour")
        return {"type": "twosided", "bsdf": {"type": "diffuse",
                                             "reflectance": _spectrum(rho)}}
    if kinds == ["kr"]:
        if mat.conductor is not None or mat.reflectance is not None:
            raise Unconvertible(f"{field}: only an ideal mirror of constant kr converts")
        return {"type": "conductor", "material": "none",
                "specular_reflectance": _spectrum(mat.kr)}
    if kinds == ["kt"] and mat.kt == 1.0 and isinstance(mat.ior, Real):
        return {"type": "dielectric", "int_ior": float(mat.ior), "ext_ior": 1.0}
    raise Unconvertible(f"{field}: one of diffuse (albedo), mirror (kr) or clear glass "
                        f"(kt = 1, a constant ior) converts (got {', '.join(kinds) or 'none'})")


def _mesh(obj, loaded: LoadedScene, field: str) -> dict:
    """A PLY or OBJ mesh with its transform; smooth: Mitsuba interpolates the file's vertex
    normals (or its own, area-weighted), so compare a mesh that carries its normals."""
    path = loaded.resolve(obj.file)
    kind = {".ply": "ply", ".obj": "obj"}.get(Path(path).suffix.lower())
    if kind is None:
        raise Unconvertible(f"{field}.file: PLY and OBJ meshes convert (got {path})")
    return {"type": kind, "filename": str(path), "face_normals": not obj.smooth,
            "to_world": obj.transform.matrix().tolist()}


def _shape(obj, mat, field: str, loaded: LoadedScene | None = None) -> dict:
    if isinstance(obj, MeshObject) and loaded is not None:
        out = _mesh(obj, loaded, field)
        out["bsdf"] = _bsdf(mat, f"{field}.material")
        return out
    if isinstance(obj, Sphere):
        out = {"type": "sphere", "center": list(map(float, obj.center)),
               "radius": float(obj.radius)}
    elif isinstance(obj, Plane) and obj.size is not None:
        n = _unit(obj.normal)
        u = obj.u_axis if obj.u_axis is not None else np.eye(3)[int(np.argmin(np.abs(n)))]
        u = _unit(np.asarray(u, float) - np.dot(u, n) * n)
        v = np.cross(n, u)
        out = {"type": "rectangle", "to_world": _frame(obj.point, u * obj.size[0] / 2,
                                                        v * obj.size[1] / 2, n)}
    elif isinstance(obj, Box):
        half = np.asarray(obj.size, float) / 2
        out = {"type": "cube", "to_world": _frame(obj.center, [half[0], 0, 0],
                                                   [0, half[1], 0], [0, 0, half[2]])}
    else:
        raise Unconvertible(f"{field}: spheres, rectangles, boxes and meshes convert "
                            f"(got {obj.type}{' without size' if obj.type == 'plane' else ''})")
    if obj.transform.matrix().tolist() != np.eye(4).tolist():
        raise Unconvertible(f"{field}.transform: give the shape in world coordinates")
    out["bsdf"] = _bsdf(mat, f"{field}.material")
    if mat.emission is not None:
        out["emitter"] = {"type": "area", "radiance": _spectrum(
            mat.emission_radiance * _flat(mat.emission, f"{field}.material.emission"))}
    return out


def _light(light, field: str) -> dict:
    scale = _flat(light.spectrum, f"{field}.spectrum")
    if isinstance(light, PointLight):
        return {"type": "point", "position": list(map(float, light.position)),
                "intensity": _spectrum(light.intensity * scale)}
    if isinstance(light, AreaLight) and light.shape == "rect":
        u, v = np.asarray(light.u, float), np.asarray(light.v, float)
        centre = np.asarray(light.corner, float) + (u + v) / 2
        return {"type": "rectangle", "to_world": _frame(centre, u / 2, v / 2,
                                                         _unit(np.cross(u, v))),
                "bsdf": {"type": "diffuse", "reflectance": _spectrum(0.0)},
                "emitter": {"type": "area", "radiance": _spectrum(light.radiance * scale)}}
    raise Unconvertible(f"{field}: point lights and rectangular area lights convert "
                        f"(got {light.type})")


def to_mitsuba(loaded: LoadedScene, spp: int) -> dict:
    """The Mitsuba 3 scene dict of ``loaded`` (``to_world`` as 4×4 row lists, which the
    runner turns into transforms), rendered by ``path`` (or ``ptracer`` for our light
    tracing) into an XYZ film."""
    m, r, cam = loaded.model, loaded.model.render, loaded.model.camera
    if cam.type != "perspective":
        raise Unconvertible("camera.type: only a perspective camera converts")
    if r.filter != "box":
        raise Unconvertible("render.filter: only the box filter converts (Mitsuba's "
                            "Gaussian is not ours)")
    if r.ambient > 0 or not r.fresnel_split:
        raise Unconvertible("render: ambient light and fixed Kr/Kt splits do not convert")
    integrator = {"path": "path", "light": "ptracer"}.get(r.integrator)
    if integrator is None:
        raise Unconvertible(f"render.integrator: path or light converts (got {r.integrator})")
    out: dict = {
        "type": "scene",
        "integrator": {"type": integrator, "max_depth": r.max_depth + 2},
        "sensor": {"type": "perspective", "fov": float(cam.fov_deg), "fov_axis": "y",
                   "look_at": {"origin": list(map(float, cam.eye)),
                               "target": list(map(float, cam.look_at)),
                               "up": list(map(float, cam.up))},
                   "sampler": {"type": "independent", "sample_count": int(spp)},
                   "film": {"type": "hdrfilm", "width": r.width, "height": r.height,
                            "rfilter": {"type": "box"}, "pixel_format": "xyz"}}}
    for i, obj in enumerate(m.objects):
        mat = obj.material if not isinstance(obj.material, str) else m.materials[obj.material]
        out[f"object{i}"] = _shape(obj, mat, f"objects[{i}]", loaded)
    for i, light in enumerate(m.lights):
        out[f"light{i}"] = _light(light, f"lights[{i}]")
    bg = r.background
    if bg.type == "constant":
        out["background"] = {"type": "constant", "radiance": _spectrum(
            bg.radiance * _flat(bg.spectrum, "render.background.spectrum"))}
    elif bg.type != "black":
        raise Unconvertible("render.background: black or constant converts")
    return out
