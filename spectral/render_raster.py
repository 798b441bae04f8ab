"""Host driver of the rasterizer: flat, Gouraud and Phong shading of triangle meshes.

:func:`raster` renders a mesh file, a :class:`~spectral.meshes.MeshData`, a scene file, a
built-in scene name or a loaded scene, and returns a :class:`RasterResult`. For repeated
frames of one mesh (an animation, the benchmark) build a :class:`Rasterizer` once and call its
:meth:`Rasterizer.render`.

The kernels are in :mod:`kernels.raster`; this module packs arrays, bins triangles to screen
tiles, clips the few triangles that cross the near plane (in clip space, Sutherland–Hodgman,
numpy), and launches the tiles from a thread pool, one worker per core by default. The image
is bit-identical for any number of threads.

Colour conventions
------------------
- A bare mesh gets :class:`RasterMaterial` (``rgb`` is *linear* RGB, used as it is) and a
  :class:`RasterLight` (``rgb`` is the light's I per channel, linear), plus a little ambient.
- A scene follows the tracer's conventions (:func:`spectral.pack.resolve_spectrum`): an RGB
  material colour is display-encoded sRGB and is decoded to linear; a spectral reflectance is
  taken under D65; a light's spectrum has unit luminance, times its ``intensity``; all become
  linear sRGB through :mod:`spectral.colour`. Only point lights light a raster; the scene's
  ``render.attenuation`` (none, inverse square or eq. (5)), ``render.ambient`` and
  ``render.exposure_stops`` apply. Spheres, boxes and planes are tessellated; textures are
  not drawn (a checker becomes the mean of its colours); prisms and lenses are skipped with
  a warning.
- The reflection model is eq. (1)–(5) per RGB channel (:mod:`kernels.shading`): Ka and Kd carry
  the surface colour, Ks is the same for every channel.
- Images are linear RGB floats; :func:`save_png` clamps to [0, 1] and sRGB-encodes.
"""

from __future__ import annotations

import functools
import math
import os
import time
import warnings
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from spectral import meshes as M
from spectral.camera import camera_frame, projection_matrix, view_matrix
from spectral.errors import UserError

SHADINGS = {"flat": 0, "gouraud": 1, "phong": 2}
ATTENUATIONS = {"none": 0, "inverse_square": 1, "eq5": 2}
TILE_PX = 16
GUARD_PX = float(1 << 18)        # beyond this many pixels off screen a triangle is clipped
NO_XY_HOST = 1 << 30             # kernels.raster.NO_XY: a vertex with no screen position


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


@dataclass
class RasterResult:
    """A rendered frame.

    ``image`` is (H, W, 3) linear RGB. The buffers are per sample, at ``ssaa`` times the
    resolution (the same as the image when ``ssaa == 1``): ``intensity`` the shaded linear RGB
    before the box filter, ``ndc_z`` the z-buffer (NDC depth, 3 on the background), ``depth``
    the distance along the camera's axis (inf on the background), ``face_id`` the visible face
    of the mesh (−1 on the background), ``normal``
    the shading normal (Phong: interpolated and renormalised; flat: the face normal; Gouraud:
    the interpolated vertex normal, renormalised), all turned towards the viewer.
    """

    image: np.ndarray
    intensity: np.ndarray
    ndc_z: np.ndarray
    face_id: np.ndarray
    normal: np.ndarray
    shading: str
    ssaa: int
    near: float
    far: float
    orthographic: bool
    timings: dict = field(default_factory=dict)

    @functools.cached_property
    def depth(self) -> np.ndarray:
        """Distance along the camera's axis (inf on the background), from the z-buffer."""
        z = self.ndc_z.astype(np.float64)
        n, f = self.near, self.far
        with np.errstate(divide="ignore", invalid="ignore"):
            if self.orthographic:
                d = (z * (f - n) + (f + n)) / 2
            else:
                d = 2 * f * n / ((f + n) - z * (f - n))
        return np.where(self.face_id >= 0, d, np.inf)

    def luminance(self) -> np.ndarray:
        """Rec. 709 / sRGB luminance of the linear image, (H, W)."""
        return self.image @ np.array([0.2126, 0.7152, 0.0722], np.float32)

    def save_png(self, path) -> Path:
        return save_png(self.image, path)


# --------------------------------------------------------------------------- warp

def _warp():
    """warp, initialised quietly (through spectral._warp where the project has it)."""
    from spectral._warp import wp

    import kernels.raster as K

    return wp, K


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
    from spectral.scene import Camera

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


def _linear_rgb(spec, role: str) -> np.ndarray:
    """A scene's colour or spectrum as linear sRGB, the way the tracer reads it."""
    from spectral import colour as C
    from spectral import spectrum as S
    from spectral.pack import resolve_spectrum

    if role == "reflectance":
        if isinstance(spec, (int, float)):
            return np.full(3, float(spec))
        if isinstance(spec, tuple):
            return C.decode_srgb(np.clip(np.asarray(spec, float), 0.0, 1.0))
        s = resolve_spectrum(spec, role) * S.d65().scaled_to_luminance(1.0)
    else:
        s = resolve_spectrum(spec, role)
    return np.asarray(C.xyz_to_linear_srgb(C.spectrum_to_xyz(s)), np.float64)


def _material(mat) -> RasterMaterial:
    if isinstance(mat, RasterMaterial):
        return mat
    tex = getattr(mat, "texture", None)
    rgb = _linear_rgb(mat.colour, "reflectance")
    if tex is not None and tex.type == "checker":
        # a texture is not drawn: a checker becomes the mean of its two colours
        rgb = rgb * (_linear_rgb(tex.colour_a, "reflectance")
                     + _linear_rgb(tex.colour_b, "reflectance")) / 2
    return RasterMaterial(mat.ka, mat.kd_effective, mat.ks, mat.p, tuple(float(x) for x in rgb))


def _plane_mesh(obj) -> M.MeshData:
    """A scene plane as triangles: a disk (64 sides), a rectangle, or for an infinite plane a
    square of 1 km."""
    n = np.asarray(obj.normal, float)
    n /= np.linalg.norm(n)
    u = np.asarray(obj.u_axis, float) if obj.u_axis is not None else np.cross(
        n, [0, 0, 1] if abs(n[1]) > 0.9 else [0, 1, 0])
    u = u - n * (u @ n)
    u /= np.linalg.norm(u)
    w = np.cross(n, u)
    p0 = np.asarray(obj.point, float)
    if obj.radius is not None:
        k = 64
        a = 2 * np.pi * np.arange(k) / k
        rim = p0 + obj.radius * (np.cos(a)[:, None] * u + np.sin(a)[:, None] * w)
        v = np.vstack([p0, rim])
        f = np.stack([np.zeros(k, int), 1 + np.arange(k), 1 + (np.arange(k) + 1) % k], 1)
        return M.MeshData(v, f.astype(np.int32), name="disk")
    su, sw = obj.size if obj.size is not None else (1e3, 1e3)
    # counter-clockwise in (u, w), and u × w = n: the faces' normal is the plane's
    c = [p0 + su / 2 * du * u + sw / 2 * dw * w for du, dw in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    return M.MeshData(np.asarray(c), np.array([[0, 1, 2], [0, 2, 3]], np.int32), name="plane")


def _scene_parts(loaded, weighting: str) -> RasterGeometry:
    from spectral import scene as SC

    parts, skipped = [], []
    for i, obj in enumerate(loaded.model.objects):
        mat = _material(loaded.model.material_of(obj))
        if isinstance(obj, SC.MeshObject):
            mesh = M.load_mesh(loaded.resolve(obj.file), source=loaded.source,
                               field=f"objects[{i}].file")
            smooth = obj.smooth
        elif isinstance(obj, SC.Sphere):
            ico = M.icosphere(4, obj.radius)
            mesh = M.transform_mesh(ico, _translate(obj.center))
            smooth = True
        elif isinstance(obj, SC.Box):
            mesh = M.transform_mesh(M.box(obj.size), _translate(obj.center))
            smooth = False
        elif isinstance(obj, SC.Plane):
            mesh, smooth = _plane_mesh(obj), False
        else:
            skipped.append(f"objects[{i}] ({obj.type})")
            continue
        parts.append((M.transform_mesh(mesh, obj.transform.matrix()), mat, smooth))
    if skipped:
        warnings.warn(f"{loaded.source}: the rasterizer does not draw {', '.join(skipped)}",
                      RasterWarning, stacklevel=3)
    if not parts:
        raise UserError("scene has nothing the rasterizer can draw (meshes, spheres, boxes, "
                        "planes)", source=loaded.source)
    return geometry_from_meshes(parts, weighting)


def _translate(t) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = t
    return m


def setup_from_scene(loaded, weighting: str = "equal") -> RasterSetup:
    """Geometry, camera, point lights, ambient and attenuation of a loaded scene."""
    from spectral import scene as SC

    geom = _scene_parts(loaded, weighting)
    model = loaded.model
    lights, other = [], 0
    for light in model.lights:
        if isinstance(light, SC.PointLight):
            rgb = light.intensity * _linear_rgb(light.spectrum, "light")
            lights.append(RasterLight(tuple(light.position), tuple(float(x) for x in rgb)))
        else:
            other += 1
    if other:
        warnings.warn(f"{loaded.source}: the rasterizer uses point lights only; {other} "
                      "other light(s) ignored", RasterWarning, stacklevel=2)
    r = model.render
    ambient = r.ambient * _linear_rgb(r.ambient_spectrum, "light") if r.ambient > 0 else np.zeros(3)
    # the scene's exposure scales every light (the model is linear in them), as in the tracer
    gain = 2.0 ** r.exposure_stops
    lights = [RasterLight(li.position, tuple(gain * c for c in li.rgb)) for li in lights]
    return RasterSetup(geom, model.camera, lights, tuple(float(x) * gain for x in ambient),
                       r.attenuation, r.eq5_k, (r.width, r.height))


def _resolve_input(src, weighting: str, material) -> RasterSetup:
    from spectral.scene import LoadedScene, load_scene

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


# --------------------------------------------------------------------------- clipping

def _plane_dist(c: np.ndarray, plane) -> np.ndarray:
    # written out (not a matmul) so the same point always gives the same bits
    return c[..., 0] * plane[0] + c[..., 1] * plane[1] + c[..., 2] * plane[2] + c[..., 3] * plane[3]


def _lex_greater(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.zeros(a.shape[:-1], bool)
    decided = np.zeros_like(out)
    for k in range(a.shape[-1]):
        gt, lt = a[..., k] > b[..., k], a[..., k] < b[..., k]
        out |= ~decided & gt
        decided |= gt | lt
    return out


def clip_polygons(verts: np.ndarray, orig: np.ndarray, planes) -> tuple:
    """Sutherland–Hodgman clipping of triangles in clip space against planes p·c >= 0.

    Parameters
    ----------
    verts : (K, 3, D) — clip coordinates in ``[..., :4]``, attributes after them (clipped
        linearly, as clip space is linear in the attributes).
    orig : (K, 3) int — the mesh vertex each corner is; kept for corners that survive, −1 for
        vertices the clipping makes.
    planes : sequence of 4-vectors.

    Returns
    -------
    (P, O, n): (K, 3 + len(planes), D) polygon vertices, their origins, and vertex counts.
    An edge is cut with its end points in a fixed (lexicographic) order, so two triangles that
    share the edge make bit-identical new vertices: no crack along a clipped edge.
    """
    k, _, d = verts.shape
    maxv = 3 + len(planes)
    P = np.zeros((k, maxv, d))
    P[:, :3] = verts
    O = np.full((k, maxv), -1, np.int64)
    O[:, :3] = orig
    n = np.full(k, 3)
    slots = np.arange(maxv)[None, :]
    rows = np.arange(k)[:, None]
    for plane in planes:
        valid = slots < n[:, None]
        nxt = np.where(slots + 1 < n[:, None], slots + 1, 0)
        Pn = P[rows, nxt]
        dist, dist_n = _plane_dist(P, plane), _plane_dist(Pn, plane)
        inside, inside_n = dist >= 0, dist_n >= 0
        keep = valid & inside
        cut = valid & (inside != inside_n)
        swap = _lex_greater(P[..., :4], Pn[..., :4])[..., None]
        A, B = np.where(swap, Pn, P), np.where(swap, P, Pn)
        dA, dB = _plane_dist(A, plane), _plane_dist(B, plane)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(cut, dA / (dA - dB), 0.0)[..., None]
        X = A + t * (B - A)
        cnt = keep.astype(np.int64) + cut
        at = np.cumsum(cnt, 1) - cnt
        Q = np.zeros_like(P)
        QO = np.full_like(O, -1)
        r, s = np.nonzero(keep)
        Q[r, at[r, s]] = P[r, s]
        QO[r, at[r, s]] = O[r, s]
        r, s = np.nonzero(cut)
        Q[r, at[r, s] + keep[r, s]] = X[r, s]
        P, O, n = Q, QO, cnt.sum(1)
    return P, O, n


# --------------------------------------------------------------------------- rasterizer

def _spread_bits(x: np.ndarray) -> np.ndarray:
    x = x.astype(np.uint64) & np.uint64(0x3FF)
    for shift, mask in ((16, 0x030000FF), (8, 0x0300F00F), (4, 0x030C30C3), (2, 0x09249249)):
        x = (x | (x << np.uint64(shift))) & np.uint64(mask)
    return x


def locality_order(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A face order (Morton code of the centroids, 10 bits an axis) and a vertex order (first
    use by the ordered faces; unused vertices last) that keep neighbours close in memory."""
    c = vertices[faces].mean(1, dtype=np.float64)
    lo, hi = c.min(0), c.max(0)
    q = ((c - lo) / np.maximum(hi - lo, 1e-30) * 1023.0).astype(np.int64)
    code = _spread_bits(q[:, 0]) | (_spread_bits(q[:, 1]) << np.uint64(1)) | (
        _spread_bits(q[:, 2]) << np.uint64(2))
    face_order = np.argsort(code, kind="stable")
    flat = faces[face_order].reshape(-1)
    first = np.full(len(vertices), len(flat), np.int64)
    used, at = np.unique(flat, return_index=True)
    first[used] = at
    vert_order = np.argsort(first, kind="stable")
    return face_order, vert_order


class _Grow:
    """numpy arrays with spare capacity at the end, viewed by Warp without a copy."""

    def __init__(self, wp, specs: dict, n: int):
        self.wp, self.specs, self.cap, self.np, self.wa = wp, specs, 0, {}, {}
        self.ensure(n)

    def ensure(self, n: int) -> None:
        if n <= self.cap:
            return
        cap = max(n + n // 8, n + 256)
        for name, (shape, np_dtype, wp_dtype) in self.specs.items():
            new = np.zeros((cap,) + shape, np_dtype)
            if name in self.np:
                new[: self.cap] = self.np[name]
            self.np[name] = new
            self.wa[name] = self.wp.array(new, dtype=wp_dtype, device="cpu", copy=False)
        self.cap = cap


class Rasterizer:
    """A mesh prepared for repeated frames: arrays packed once, a thread pool, buffers kept.

    Parameters
    ----------
    geometry : RasterGeometry (see :func:`geometry_from_meshes`) or RasterSetup.
    threads : workers (default: one per core). The image does not depend on it.
    tile : screen tile edge in pixels (a power of two).
    reorder : store faces in Morton order of their centroids and vertices in order of first
        use, for memory locality (``face_id`` in results still numbers the faces as given).
    """

    def __init__(self, geometry, *, threads: int | None = None, tile: int = TILE_PX,
                 reorder: bool = True):
        wp, K = _warp()
        self.wp, self.K = wp, K
        if isinstance(geometry, RasterSetup):
            geometry = geometry.geometry
        self.geom = g = geometry
        self.threads = max(1, int(threads or os.cpu_count() or 1))
        if tile < 1 or tile & (tile - 1):
            raise UserError(f"tile size must be a power of two (got {tile})")
        self.tile = int(tile)
        self._pool = ThreadPoolExecutor(self.threads) if self.threads > 1 else None
        self.n_verts, self.n_faces = len(g.vertices), len(g.faces)
        face_order, vert_order = (locality_order(g.vertices, g.faces) if reorder else
                                  (np.arange(self.n_faces), np.arange(self.n_verts)))
        v3, i32 = ((3,), np.float32, wp.vec3), ((), np.int32, wp.int32)
        self.vert = _Grow(wp, {"pos": v3, "nrm": v3, "col": v3, "mat": i32,
                               "xy": ((2,), np.int32, wp.vec2i), "z": ((), np.float32, float),
                               "inv_w": ((), np.float32, float), "i_front": v3, "i_back": v3,
                               "used": i32}, self.n_verts)
        self.tri = _Grow(wp, {"faces": ((3,), np.int32, wp.vec3i), "tri": i32, "clip": i32,
                              "box": ((4,), np.int32, wp.vec4i)}, self.n_faces)
        self.src = _Grow(wp, {"face_src": i32}, 1)
        V = self.vert.np
        V["pos"][: self.n_verts] = g.vertices[vert_order]
        V["nrm"][: self.n_verts] = g.normals[vert_order]
        V["col"][: self.n_verts] = g.colours[vert_order]
        V["mat"][: self.n_verts] = g.vertex_material[vert_order]
        new_index = np.empty(self.n_verts, np.int64)
        new_index[vert_order] = np.arange(self.n_verts)
        self.tri.np["faces"][: self.n_faces] = new_index[g.faces[face_order]]
        self.face_id = wp.array(face_order.astype(np.int32), dtype=wp.int32, device="cpu")
        self.mats = K.Materials()
        for name in ("ka", "kd", "ks", "p"):
            setattr(self.mats, name, wp.array(np.array([getattr(m, name) for m in g.materials],
                                                       np.float32), dtype=float, device="cpu"))
        self._frame, self._orders, self._stamp = {}, {}, 0
        wp.load_module(K, device="cpu")

    # ------------------------------------------------------------------ helpers
    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _launch_all(self, launches) -> None:
        for kern, dim, inputs in launches:
            if dim > 0:
                self.wp.launch(kern, dim=dim, inputs=inputs, device="cpu")

    def _run(self, jobs) -> None:
        """Run jobs (each a list of (kernel, dim, inputs) launches, in order) on the pool."""
        jobs = [j for j in jobs if any(dim > 0 for _, dim, _ in j)]
        if self._pool is None or len(jobs) <= 1:
            for job in jobs:
                self._launch_all(job)
            return
        for fut in [self._pool.submit(self._launch_all, job) for job in jobs]:
            fut.result()

    def _blocks(self, n: int) -> int:
        """Threads for n items at kernels.raster.BLOCK items a thread."""
        return -(-int(n) // int(self.K.BLOCK))

    @staticmethod
    def _split(n: int, parts: int) -> list[tuple[int, int]]:
        edges = np.linspace(0, n, max(1, min(parts, n)) + 1).astype(np.int64)
        return [(int(a), int(b - a)) for a, b in zip(edges[:-1], edges[1:])]

    def _tile_order(self, tiles_x: int, tiles_y: int, n_jobs: int):
        """Tile indices with rows dealt round-robin to ``n_jobs`` contiguous ranges: every job
        gets rows from the whole height of the image, so the jobs cost about the same."""
        key = ("order", tiles_x, tiles_y, n_jobs)
        if key not in self._orders:
            rows = np.arange(tiles_y)
            rows = rows[np.lexsort((rows, rows % n_jobs))]
            order = (rows[:, None] * tiles_x + np.arange(tiles_x)[None, :]).ravel()
            self._orders[key] = self.wp.array(order.astype(np.int32), dtype=self.wp.int32,
                                              device="cpu")
        return self._orders[key]

    def _buffers(self, w: int, h: int) -> dict:
        key = (w, h)
        if key not in self._frame:
            wp = self.wp
            mk = (lambda dt, shape: wp.empty(shape, dtype=dt, device="cpu"))
            self._frame = {key: {"zbuf": mk(float, (h, w)), "tri": mk(wp.int32, (h, w)),
                                 "rgb": mk(wp.vec3, (h, w)), "nrm": mk(wp.vec3, (h, w)),
                                 "face": mk(wp.int32, (h, w))}}
        return self._frame[key]

    def _near_far(self, frame, near, far):
        lo, hi = self.geom.bounds
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                            for z in (lo[2], hi[2])])
        d = (corners - frame.eye) @ frame.forward
        span = max(float(d.max() - d.min()), 1e-6)
        if far is None:
            far = float(d.max()) + 0.01 * span + 1e-6
        if near is None:
            if frame.kind == 1:
                near = float(d.min()) - 0.01 * span - 1e-6
            else:
                near = max(float(d.min()) * 0.99, far * 1e-4)
        if frame.kind != 1 and near <= 0:
            raise UserError(f"near plane must be in front of the camera (got {near})")
        if far <= near:
            raise UserError(f"far plane {far} must lie beyond the near plane {near}")
        return near, far

    def _structs(self, n_faces: int):
        K = self.K
        sv, mesh, bins = K.ScreenVerts(), K.MeshArrays(), K.Bins()
        for name in ("xy", "z", "inv_w", "i_front", "i_back", "used"):
            setattr(sv, name, self.vert.wa[name])
        for name in ("pos", "nrm", "col", "mat"):
            setattr(mesh, name, self.vert.wa[name])
        mesh.faces, mesh.face_src, mesh.n_faces = (self.tri.wa["faces"],
                                                   self.src.wa["face_src"], n_faces)
        mesh.face_id = self.face_id
        bins.tri, bins.box, bins.clip = self.tri.wa["tri"], self.tri.wa["box"], self.tri.wa["clip"]
        return sv, mesh, bins

    # ------------------------------------------------------------------ frame
    def render(self, camera=None, lights=None, *, shading: str = "phong",
               size=(512, 512), perspective_correct: bool = False,
               cull_backfaces: bool = False, ssaa: int = 1, ambient=(1.0, 1.0, 1.0),
               attenuation: str = "none", atten_k: float = 1.0, background=(0.0, 0.0, 0.0),
               near: float | None = None, far: float | None = None,
               copy: bool = True) -> RasterResult:
        """Render one frame; see :func:`raster` for the parameters.

        ``copy=False`` returns views of the rasterizer's own buffers (no copy of the image),
        valid until the next call.
        """
        wp, K = self.wp, self.K
        if shading not in SHADINGS:
            raise UserError(f"unknown shading {shading!r} (known: {', '.join(SHADINGS)})")
        if attenuation not in ATTENUATIONS:
            raise UserError(f"unknown attenuation {attenuation!r} "
                            f"(known: {', '.join(ATTENUATIONS)})")
        ssaa = int(ssaa)
        if ssaa < 1 or ssaa > 16:
            raise UserError(f"ssaa must be 1..16 (got {ssaa})")
        width, height = int(size[0]), int(size[1])
        if width < 1 or height < 1 or width * ssaa > 32768 or height * ssaa > 32768:
            raise UserError(f"image size {width}x{height} (x{ssaa} samples) is out of range "
                            "(at most 32768 samples a side)")
        camera = camera if camera is not None else default_camera(self.geom.bounds,
                                                                  radius=self.geom.radius)
        if isinstance(camera, dict):
            from spectral.scene import Camera

            camera = Camera.model_validate(camera)
        lights = default_lights(self.geom.bounds) if lights is None else lights
        t_start = time.perf_counter()
        W, H = width * ssaa, height * ssaa
        frame = camera_frame(camera, W, H)
        near, far = self._near_far(frame, near, far)
        mvp = projection_matrix(frame, near, far) @ view_matrix(frame)

        vp = K.Viewport()
        vp.width, vp.height, vp.tile = W, H, self.tile
        vp.tile_shift = self.tile.bit_length() - 1
        vp.tiles_x, vp.tiles_y = -(-W // self.tile), -(-H // self.tile)
        n_jobs = 1 if self.threads == 1 else 2 * self.threads
        vp.tile_order = self._tile_order(vp.tiles_x, vp.tiles_y, n_jobs)
        vp.guard_x, vp.guard_y = 2.0 * GUARD_PX / W, 2.0 * GUARD_PX / H
        n_tiles = vp.tiles_x * vp.tiles_y
        lit = self._lighting(frame, lights, ambient, attenuation, atten_k)
        mode = SHADINGS[shading]
        cull = int(bool(cull_backfaces))
        gouraud = 0 if mode != SHADINGS["gouraud"] else (1 if cull else 2)
        self._stamp = self._stamp % (2 ** 31 - 2) + 1
        stamp = self._stamp
        timings = {}

        # 1. vertices
        sv, mesh, bins = self._structs(self.n_faces)
        m44 = wp.mat44(*mvp.astype(np.float32).ravel())
        self._run([[(K.raster_vertices, self._blocks(n), [mesh, vp, m44, a, n, sv])]
                   for a, n in self._split(self.n_verts, self.threads)])
        t1 = time.perf_counter()
        timings["vertices"] = t1 - t_start

        # 2. classify + count; clip on the host the triangles that need it
        chunks = self._split(self.n_faces, self.threads)
        counts = np.zeros((len(chunks) + 1, n_tiles + 2), np.int32)
        bins.counts = wp.array(counts, dtype=wp.int32, device="cpu", copy=False)
        self._run([[(K.raster_bin_count, self._blocks(n),
                      [mesh, sv, vp, m44, a, n, c, cull, 0, stamp, bins])]
                   for c, (a, n) in enumerate(chunks)])
        n_pieces = n_new = 0
        if counts[:, n_tiles + 1].any():
            ids = np.sort(np.concatenate([self.tri.np["clip"][a:a + counts[c, n_tiles + 1]]
                                          for c, (a, _) in enumerate(chunks)]))
            n_pieces, n_new = self._clip(ids, mvp, vp)
            sv, mesh, bins = self._structs(self.n_faces)
            bins.counts = wp.array(counts, dtype=wp.int32, device="cpu", copy=False)
            self._run([[(K.raster_bin_count, self._blocks(n_pieces),
                          [mesh, sv, vp, m44, self.n_faces, n_pieces, len(chunks), cull, 1,
                           stamp, bins])]])
        chunks = chunks + [(self.n_faces, n_pieces)]
        if gouraud:     # light the vertices of the drawn triangles (and those clipping made)
            self._run([[(K.raster_gouraud, self._blocks(n),
                          [mesh, self.mats, lit, a, n, stamp, gouraud, sv])]
                       for a, n in self._split(self.n_verts + n_new, self.threads)])
        t2 = time.perf_counter()
        timings["bin_count"] = t2 - t1

        # 3. bin: tile lists hold draw-list entries, chunk after chunk (triangle order)
        per_tile = counts[:, :n_tiles].astype(np.int64)
        start = np.zeros(n_tiles + 1, np.int64)
        np.cumsum(per_tile.sum(0), out=start[1:])
        total = int(start[-1])
        if total >= 2 ** 31:
            raise UserError("too many triangle-tile pairs for one frame; use a larger tile")
        cursor = np.empty((len(per_tile), n_tiles), np.int32)   # where each chunk's run begins
        run = start[:-1].copy()
        for c, row in enumerate(per_tile):
            cursor[c] = run
            run += row
        wcursor = wp.array(cursor, dtype=wp.int32, device="cpu", copy=False)
        lists = wp.empty(max(total, 1), dtype=wp.int32, device="cpu")
        self._run([[(K.raster_bin_write, self._blocks(int(counts[c, n_tiles])),
                     [bins, vp, a, int(counts[c, n_tiles]), c, wcursor, lists])]
                   for c, (a, _) in enumerate(chunks)])
        tile_start = wp.array(start.astype(np.int32), dtype=wp.int32, device="cpu")
        t3 = time.perf_counter()
        timings["bin_write"] = t3 - t2

        # 4. tiles: visibility, then shading, tile range by tile range
        buf = self._buffers(W, H)
        bg = wp.vec3(*[float(x) for x in np.broadcast_to(np.asarray(background, float), (3,))])
        persp = int(bool(perspective_correct))
        self._run([[(K.raster_tiles, n, [mesh, sv, vp, a, bins, tile_start, lists,
                                          buf["zbuf"], buf["tri"]]),
                    (K.raster_shade, n, [mesh, self.mats, lit, sv, vp, a, mode, persp, bg,
                                         buf["tri"], buf["rgb"], buf["nrm"], buf["face"]])]
                   for a, n in self._split(n_tiles, n_jobs)])
        t4 = time.perf_counter()
        timings["tiles"] = t4 - t3

        out = {k: buf[k].numpy() for k in ("rgb", "nrm", "zbuf", "face")}
        if copy:
            out = {k: v.copy() for k, v in out.items()}
        rgb = out["rgb"]
        image = rgb if ssaa == 1 else rgb.reshape(height, ssaa, width, ssaa, 3).mean((1, 3))
        timings["total"] = time.perf_counter() - t_start
        timings["clipped_pieces"] = n_pieces
        timings["bin_entries"] = total
        return RasterResult(image, rgb, out["zbuf"], out["face"], out["nrm"], shading, ssaa,
                            near, far, frame.kind == 1, timings)

    def _lighting(self, frame, lights, ambient, attenuation, atten_k):
        wp, K = self.wp, self.K
        lit = K.Lighting()
        lit.eye = wp.vec3(*frame.eye.astype(np.float32))
        lit.forward = wp.vec3(*frame.forward.astype(np.float32))
        lit.ortho = int(frame.kind == 1)
        amb = np.broadcast_to(np.asarray(ambient, np.float64), (3,))
        lit.ambient = wp.vec3(*amb.astype(np.float32))
        pos, rgb = [], []
        for light in lights:
            if not isinstance(light, RasterLight):
                light = RasterLight(tuple(light.position), tuple(
                    float(x) for x in light.intensity * _linear_rgb(light.spectrum, "light")))
            pos.append(light.position)
            rgb.append(np.broadcast_to(np.asarray(light.rgb, np.float64), (3,)))
        lit.n_lights = len(pos)
        pos = np.asarray(pos, np.float32).reshape(-1, 3) if pos else np.zeros((1, 3), np.float32)
        rgb = np.asarray(rgb, np.float32).reshape(-1, 3) if rgb else np.zeros((1, 3), np.float32)
        lit.light_pos = wp.array(pos, dtype=wp.vec3, device="cpu")
        lit.light_rgb = wp.array(rgb, dtype=wp.vec3, device="cpu")
        lit.atten = ATTENUATIONS[attenuation]
        lit.atten_k = float(atten_k)
        return lit

    def _clip(self, ids: np.ndarray, mvp: np.ndarray, vp) -> tuple[int, int]:
        """Clip triangles ``ids`` against the near plane and the guard band in clip space;
        append their pieces (as triangles n_faces + k) and the vertices clipping made (with
        position, normal and colour interpolated). Returns (pieces, new vertices)."""
        K, wp = self.K, self.wp
        N, Mf = self.n_verts, self.n_faces
        V = self.vert.np
        f = self.tri.np["faces"][ids]
        names = ["pos", "nrm", "col"]
        pos = V["pos"][f].astype(np.float64)
        # written out, not a matmul (whose blocking may round rows differently): a vertex
        # shared by two clipped triangles must get the same clip coordinates in both
        clip = np.stack([pos[..., 0] * m[0] + pos[..., 1] * m[1] + pos[..., 2] * m[2] + m[3]
                         for m in mvp], -1)
        data = np.concatenate([clip] + [V[n][f].astype(np.float64) for n in names], -1)
        gx, gy = 0.5 * vp.guard_x, 0.5 * vp.guard_y
        planes = [(0, 0, 1, 1), (1, 0, 0, gx), (-1, 0, 0, gx), (0, 1, 0, gy), (0, -1, 0, gy)]
        P, O, n = clip_polygons(data, f, planes)
        live = np.arange(P.shape[1])[None, :] < n[:, None]
        # a corner kept as it is must have a screen position; else it is remade from P
        kept_ok = np.zeros_like(live)
        kept_ok[O >= 0] = V["xy"][O[O >= 0], 0] != NO_XY_HOST
        new = live & ~kept_ok
        n_new = int(new.sum())
        vid = np.where(new, 0, O)
        vid[new] = N + np.arange(n_new)
        tris, src = [], []
        for i in range(1, P.shape[1] - 1):
            sel = n > i + 1
            tris.append(np.stack([vid[sel, 0], vid[sel, i], vid[sel, i + 1]], 1))
            src.append(ids[sel])
        tris = np.concatenate(tris).astype(np.int32)
        src = np.concatenate(src).astype(np.int32)
        self.vert.ensure(N + n_new)
        self.tri.ensure(Mf + len(tris))
        self.src.ensure(len(tris))
        V = self.vert.np
        rows = P[new]
        col = 4
        for name in names:
            V[name][N:N + n_new] = rows[:, col:col + 3]
            col += 3
        V["mat"][N:N + n_new] = np.broadcast_to(V["mat"][f[:, 0]][:, None], O.shape)[new]
        self.tri.np["faces"][Mf:Mf + len(tris)] = tris
        self.src.np["face_src"][: len(src)] = src
        if n_new:
            sv = self._structs(Mf)[0]
            clip32 = wp.array(rows[:, :4].astype(np.float32), dtype=wp.vec4, device="cpu")
            wp.launch(K.raster_project, dim=n_new, inputs=[vp, N, clip32, sv], device="cpu")
        return len(tris), n_new


# --------------------------------------------------------------------------- front door

def raster(mesh_or_scene, *, shading: str = "phong", size=None, lights=None, camera=None,
           perspective_correct: bool = False, cull_backfaces: bool = False, ssaa: int = 1,
           threads: int | None = None, distance_term: bool | None = None,
           atten_k: float | None = None, weighting: str = "equal", material=None,
           ambient=None, background=(0.0, 0.0, 0.0), near: float | None = None,
           far: float | None = None) -> RasterResult:
    """Rasterize a mesh or a scene with flat, Gouraud or Phong shading.

    Parameters
    ----------
    mesh_or_scene : a mesh file (OBJ, PLY, STL, GLB/GLTF, OFF), a :class:`MeshData`, a scene
        TOML file, a built-in scene name, a :class:`~spectral.scene.LoadedScene`, or a
        :class:`RasterGeometry`/:class:`RasterSetup`.
    shading : ``"flat"`` (one colour per face, from its normal), ``"gouraud"`` (the model at
        the vertices, intensities interpolated, eq. (7)–(9)) or ``"phong"`` (normals
        interpolated and renormalised, the model per pixel).
    size : (width, height); default 512×512 for a mesh, the scene's size for a scene.
    lights : :class:`RasterLight` or scene ``PointLight`` list; default: the scene's point
        lights, or one white light framing a bare mesh.
    camera : :class:`spectral.scene.Camera` (or its dict); default: the scene's, or one that
        frames the mesh's bounding box. Perspective and orthographic (a thin lens draws as a
        pinhole).
    perspective_correct : interpolate with perspective correction (divide by clip w) instead
        of linearly in screen space as the text does.
    cull_backfaces : skip triangles that face away from the camera. Without culling, a face
        seen from behind is shaded with its normal turned towards the viewer.
    ssaa : supersampling: render at ssaa× the resolution and average ssaa×ssaa boxes.
    threads : workers (default one per core); the result does not depend on it.
    distance_term : apply eq. (5)'s 1/(R + k), R the distance from the eye to the point; by
        default a scene's ``render.attenuation`` applies, and none for a bare mesh.
    atten_k : eq. (5)'s k (default the scene's ``render.eq5_k``, or 1).
    weighting : vertex-normal weighting, eq. (6): ``"equal"``, ``"area"`` or ``"angle"``.
    material : :class:`RasterMaterial` or scene ``Material`` for a bare mesh.
    ambient : Ia, a number or an RGB triple (default 1 for a mesh, the scene's ambient).
    near, far : clip planes along the view axis (default from the bounding box).

    Returns
    -------
    RasterResult
    """
    setup = _resolve_input(mesh_or_scene, weighting, material)
    if size is None:
        size = setup.size or (512, 512)
    attenuation = setup.attenuation
    if distance_term is not None:
        attenuation = "eq5" if distance_term else "none"
    with Rasterizer(setup.geometry, threads=threads) as r:
        return r.render(camera if camera is not None else setup.camera,
                        lights if lights is not None else setup.lights, shading=shading,
                        size=size, perspective_correct=perspective_correct,
                        cull_backfaces=cull_backfaces, ssaa=ssaa,
                        ambient=setup.ambient if ambient is None else ambient,
                        attenuation=attenuation,
                        atten_k=setup.atten_k if atten_k is None else atten_k,
                        background=background, near=near, far=far)


def to_srgb8(image: np.ndarray) -> np.ndarray:
    """Linear RGB → 8-bit display sRGB (clamped to [0, 1], IEC 61966-2-1 encoded)."""
    lin = np.clip(np.nan_to_num(np.asarray(image, np.float64)), 0.0, 1.0)
    enc = np.where(lin <= 0.0031308, 12.92 * lin, 1.055 * np.power(lin, 1 / 2.4) - 0.055)
    return np.round(enc * 255.0).astype(np.uint8)


def save_png(image: np.ndarray, path) -> Path:
    """Write a linear RGB image as an sRGB PNG, atomically (temp file, then rename)."""
    import imageio.v3 as iio

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = p.with_name(f".{p.name}.{os.getpid()}.tmp")
    try:
        iio.imwrite(tmp, to_srgb8(image), extension=".png")
        os.replace(tmp, p)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return p
