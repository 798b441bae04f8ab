"""What the rasterizer draws: materials, lights, geometry, and their making from meshes or scenes.

Also the defaults a frame takes from the geometry's bounding box (camera, light, clip planes)
and the checks of a frame's parameters.

A bare mesh gets :class:`RasterMaterial` (``rgb`` is *linear* RGB, used as it is) and a
:class:`RasterLight` (``rgb`` is the light's I per channel, linear), plus a little ambient.

A scene follows the tracer's conventions (:func:`spectral.device.pack.resolve_spectrum`): an
RGB material colour is display-encoded sRGB and is decoded to linear; a spectral reflectance is
taken under D65; a light's spectrum has unit luminance, times its ``intensity``; all become
linear sRGB through :mod:`spectral.physics.colour`. Only point lights light a raster; the
scene's ``render.attenuation`` (none, inverse square or eq. (5)), ``render.ambient`` and
``render.exposure_stops`` apply. Spheres, boxes and planes are tessellated
(:mod:`spectral.geometry.tessellate`); textures are not drawn (a checker becomes the mean of
its colours); prisms and lenses are skipped with a :class:`RasterWarning`.

The reflection model is eq. (1)–(5) per RGB channel (:mod:`kernels.shading`): Ka and Kd carry
the surface colour, Ks is the same for every channel.
"""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from kernels.codes import ATTENUATIONS, CAMERA_ORTHOGRAPHIC, SHADINGS
from spectral import limits
from spectral.errors import ParameterError, UserError
from spectral.geometry import meshes as M
from spectral.geometry.tessellate import tessellate
from spectral.scene import Camera, LoadedScene, MeshObject, PointLight, Sphere, load_scene


class RasterWarning(UserWarning):
    """Parts of a scene the rasterizer draws approximately or not at all."""


# --------------------------------------------------------------------------- inputs

@dataclass(frozen=True)
class RasterMaterial:
    """Coefficients of eq. (1)–(5); ``rgb`` is the surface colour C (linear RGB)."""

    ka: float = 0.1
    kd: float = 0.7
    ks: float = 0.5
    p: float = 32.0
    rgb: tuple[float, float, float] = (0.9, 0.55, 0.25)


@dataclass(frozen=True)
class RasterLight:
    """A point light: position and I per channel (linear RGB)."""

    position: tuple[float, float, float]
    rgb: tuple[float, float, float] = (1.0, 1.0, 1.0)


@dataclass
class RasterGeometry:
    """What the kernels draw: world-space vertices with normals, colours and materials."""

    vertices: np.ndarray            # (N, 3) float32
    normals: np.ndarray             # (N, 3) float32, eq. (6)
    colours: np.ndarray             # (N, 3) float32, surface colour C per vertex
    vertex_material: np.ndarray     # (N,) int32
    faces: np.ndarray               # (M, 3) int32
    materials: list[RasterMaterial]

    @functools.cached_property
    def bounds(self) -> np.ndarray:
        """(2, 3) lower and upper corner of the bounding box (computed once)."""
        v = self.vertices
        return np.array([[v[:, k].min() for k in range(3)], [v[:, k].max() for k in range(3)]],
                        np.float64)

    @functools.cached_property
    def radius(self) -> float:
        """Radius of the sphere about the box's centre that holds every vertex."""
        c = self.bounds.mean(0).astype(np.float32)
        return max(float(np.sqrt(((self.vertices - c) ** 2).sum(1).max())), 1e-9)


@dataclass
class RasterSetup:
    """A geometry with the camera and lights of a scene (or the defaults for a bare mesh)."""

    geometry: RasterGeometry
    camera: object
    lights: list[RasterLight]
    ambient: tuple[float, float, float]
    attenuation: str = "none"
    atten_k: float = 1.0
    size: tuple[int, int] | None = None


# --------------------------------------------------------------------------- geometry

def geometry_from_meshes(parts: list[tuple[M.MeshData, RasterMaterial, bool]],
                         weighting: str = "equal") -> RasterGeometry:
    """Concatenate (mesh, material, smooth) parts; vertex normals by eq. (6) per part."""
    vs, ns, cs, ms, fs, mats = [], [], [], [], [], []
    base = 0
    for mesh, mat, smooth in parts:
        if not smooth:
            mesh = M.unshare_vertices(mesh)
        v = mesh.vertices
        n = M.vertex_normals(v, mesh.faces, weighting)
        c = mesh.vertex_colors if mesh.vertex_colors is not None else np.broadcast_to(
            np.asarray(mat.rgb, np.float64), v.shape)
        vs.append(v)
        ns.append(n)
        cs.append(c)
        ms.append(np.full(len(v), len(mats), np.int32))
        fs.append(mesh.faces + base)
        mats.append(mat)
        base += len(v)
    f32 = (lambda parts_: np.ascontiguousarray(np.concatenate(parts_), np.float32))
    return RasterGeometry(f32(vs), f32(ns), f32(cs), np.concatenate(ms),
                          np.ascontiguousarray(np.concatenate(fs), np.int32), mats)


def default_camera(bounds: np.ndarray, fov_deg: float = 40.0, radius: float | None = None):
    """A perspective camera that frames a bounding box (or the sphere of ``radius`` about its
    centre), from the front and a little above."""
    lo, hi = np.asarray(bounds, np.float64)
    centre = (lo + hi) / 2
    radius = radius or max(float(np.linalg.norm(hi - lo)) / 2, 1e-9)
    direction = np.array([0.0, 0.43, 0.9]) / np.linalg.norm([0.0, 0.43, 0.9])
    dist = radius / math.sin(math.radians(fov_deg) / 2) * 1.02
    eye = centre + direction * dist
    return Camera(type="perspective", eye=tuple(eye), look_at=tuple(centre), up=(0, 1, 0),
                  fov_deg=fov_deg)


def default_lights(bounds: np.ndarray) -> list[RasterLight]:
    """One white point light above, right and in front of the box (about 7 radii away)."""
    lo, hi = np.asarray(bounds, np.float64)
    centre, radius = (lo + hi) / 2, max(float(np.linalg.norm(hi - lo)) / 2, 1e-9)
    d = np.array([3.0, 4.0, 5.0]) / math.sqrt(50.0)
    return [RasterLight(tuple(centre + d * 7.0 * radius), (1.0, 1.0, 1.0))]


MAX_SIDE = 32768                 # samples a side
MAX_SSAA = 16
# bytes a sample: intensity and normal (float32 x 3 each), z and face id (4 each), the
# image and its encoded copy; with the kernels' bins, about this much
BYTES_PER_SAMPLE = 48


def check_threads(threads) -> int | None:
    """``threads``: None (one per core) or an integer >= 1, else a ParameterError."""
    return None if threads is None else limits.integer("threads", threads)


def check_frame(shading: str, attenuation: str, ssaa, size) -> tuple[int, int, int]:
    """(width, height, ssaa) of a frame, or a ParameterError naming the parameter out of
    range (the same rules and messages as the command line); a frame whose buffers the
    machine's memory cannot hold is refused before anything is allocated."""
    if shading not in SHADINGS:
        raise ParameterError("shading", shading, f"one of {', '.join(SHADINGS)}")
    if attenuation not in ATTENUATIONS:
        raise ParameterError("attenuation", attenuation, f"one of {', '.join(ATTENUATIONS)}")
    ssaa = limits.integer("ssaa", ssaa, 1, MAX_SSAA)
    try:
        w, h = size
    except (TypeError, ValueError):
        raise ParameterError("size", size, "a (width, height) pair") from None
    width = limits.integer("size", w, 1, MAX_SIDE // ssaa)
    height = limits.integer("size", h, 1, MAX_SIDE // ssaa)
    limits.check_memory(width * height * ssaa * ssaa * BYTES_PER_SAMPLE, "size",
                        (width, height), f"a {width}x{height} frame at ssaa {ssaa}")
    return width, height, ssaa


def clip_planes(frame, bounds: np.ndarray, near: float | None, far: float | None):
    """(near, far) along the view axis of camera ``frame``: as given, or just around the
    bounding box ``bounds``."""
    ortho = frame.kind == CAMERA_ORTHOGRAPHIC
    lo, hi = bounds
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])])
    d = (corners - frame.eye) @ frame.forward
    span = max(float(d.max() - d.min()), 1e-6)
    if far is None:
        far = float(d.max()) + 0.01 * span + 1e-6
    if near is None:
        if ortho:
            near = float(d.min()) - 0.01 * span - 1e-6
        else:
            near = max(float(d.min()) * 0.99, far * 1e-4)
    if not ortho and near <= 0:
        raise UserError(f"near plane must be in front of the camera (got {near})")
    if far <= near:
        raise UserError(f"far plane {far} must lie beyond the near plane {near}")
    return near, far


# --------------------------------------------------------------------------- scenes

def _linear_rgb(spec, role: str) -> np.ndarray:
    """A scene's colour or spectrum as linear sRGB, the way the tracer reads it."""
    from spectral.device.pack import resolve_spectrum       # Warp and colour-science: lazy
    from spectral.physics import colour as C
    from spectral.physics import illuminants as IL
    from spectral.physics import spectrum as S

    if role == "reflectance":
        if isinstance(spec, (int, float)):
            return np.full(3, float(spec))
        if isinstance(spec, tuple):
            return C.decode_srgb(np.clip(np.asarray(spec, float), 0.0, 1.0))
        s = resolve_spectrum(spec, role) * IL.d65().scaled_to_luminance(1.0)
    else:
        s = resolve_spectrum(spec, role)
    return np.asarray(C.xyz_to_linear_srgb(S.spectrum_to_xyz(s)), np.float64)


def as_raster_light(light) -> RasterLight:
    """A :class:`RasterLight`, or a scene ``PointLight`` as one: I = intensity × its spectrum
    in linear sRGB."""
    if isinstance(light, RasterLight):
        return light
    rgb = light.intensity * _linear_rgb(light.spectrum, "light")
    return RasterLight(tuple(light.position), tuple(float(x) for x in rgb))


def _material(mat) -> RasterMaterial:
    """A :class:`RasterMaterial`, or a scene ``Material`` as one (textures not drawn)."""
    if isinstance(mat, RasterMaterial):
        return mat
    tex = getattr(mat, "texture", None)
    rgb = _linear_rgb(mat.colour, "reflectance")
    if tex is not None and tex.type == "checker":
        # a texture is not drawn: a checker becomes the mean of its two colours
        rgb = rgb * (_linear_rgb(tex.colour_a, "reflectance")
                     + _linear_rgb(tex.colour_b, "reflectance")) / 2
    return RasterMaterial(mat.ka, mat.kd_effective, mat.ks, mat.p, tuple(float(x) for x in rgb))


def _scene_parts(loaded, weighting: str) -> RasterGeometry:
    """The scene's meshes and tessellated shapes as one geometry; warns of what is skipped."""
    parts, skipped = [], []
    for i, obj in enumerate(loaded.model.objects):
        mat = _material(loaded.model.material_of(obj))
        if isinstance(obj, MeshObject):
            mesh = M.load_mesh(loaded.resolve(obj.file), source=loaded.source,
                               field=f"objects[{i}].file")
            mesh, smooth = M.transform_mesh(mesh, obj.transform.matrix()), obj.smooth
        else:
            # a sphere's vertex normals (eq. (6)) are smooth; boxes and planes are faceted
            mesh, smooth = tessellate(obj), isinstance(obj, Sphere)
            if mesh is None:
                skipped.append(f"objects[{i}] ({obj.type})")
                continue
        parts.append((mesh, mat, smooth))
    if skipped:
        warnings.warn(f"{loaded.source}: the rasterizer does not draw {', '.join(skipped)}",
                      RasterWarning, stacklevel=3)
    if not parts:
        raise UserError("scene has nothing the rasterizer can draw (meshes, spheres, boxes, "
                        "planes)", source=loaded.source)
    return geometry_from_meshes(parts, weighting)


def setup_from_scene(loaded, weighting: str = "equal") -> RasterSetup:
    """Geometry, camera, point lights, ambient and attenuation of a loaded scene."""
    geom = _scene_parts(loaded, weighting)
    model = loaded.model
    lights = [as_raster_light(li) for li in model.lights if isinstance(li, PointLight)]
    other = len(model.lights) - len(lights)
    if other:
        warnings.warn(f"{loaded.source}: the rasterizer uses point lights only; {other} "
                      "other light(s) ignored", RasterWarning, stacklevel=2)
    r = model.render
    ambient = r.ambient * _linear_rgb(r.ambient_spectrum, "light") if r.ambient > 0 else np.zeros(3)
    # the scene's exposure scales every light (the model is linear in them), as in the tracer
    gain = 1.0 if r.exposure_stops == "auto" else 2.0 ** r.exposure_stops
    lights = [RasterLight(li.position, tuple(gain * c for c in li.rgb)) for li in lights]
    return RasterSetup(geom, model.camera, lights, tuple(float(x) * gain for x in ambient),
                       r.attenuation, r.eq5_k, (r.width, r.height))


def resolve_input(src, weighting: str = "equal", material=None) -> RasterSetup:
    """What :func:`~spectral.raster.raster` was given, as a :class:`RasterSetup`: a setup or
    geometry as it is, a loaded scene, a scene file or built-in name, a mesh or a mesh file
    (with ``material``, default :class:`RasterMaterial`, and the default camera and light)."""
    if isinstance(src, RasterSetup):
        return src
    if isinstance(src, RasterGeometry):
        return RasterSetup(src, default_camera(src.bounds, radius=src.radius),
                           default_lights(src.bounds), (1.0, 1.0, 1.0))
    if isinstance(src, LoadedScene):
        return setup_from_scene(src, weighting)
    if isinstance(src, M.MeshData):
        mesh = src
    else:
        p = Path(str(src)).expanduser()
        if p.suffix.lower() == ".toml" or (not p.exists() and p.suffix == ""):
            return setup_from_scene(load_scene(str(src)), weighting)
        mesh = M.load_mesh(p)
    mat = _material(material) if material is not None else RasterMaterial()
    geom = geometry_from_meshes([(mesh, mat, True)], weighting)
    return RasterSetup(geom, default_camera(geom.bounds, radius=geom.radius),
                       default_lights(geom.bounds), (1.0, 1.0, 1.0))
