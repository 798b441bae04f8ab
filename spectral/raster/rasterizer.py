"""Host driver of the rasterizer: flat, Gouraud and Phong shading of triangle meshes.

:func:`raster` renders a mesh file, a :class:`~spectral.geometry.meshes.MeshData`, a scene
file, a built-in scene name or a loaded scene (:mod:`spectral.raster.setup`), and returns a
:class:`~spectral.raster.result.RasterResult`. For repeated frames of one mesh (an animation,
the benchmark) build a :class:`Rasterizer` once and call its :meth:`Rasterizer.render`.

The kernels are in :mod:`kernels.raster_bin` and :mod:`kernels.raster_shade`; this module
runs their stages, has the few triangles that cross the near plane clipped on the host
(:mod:`spectral.raster.clipping`), and launches the tiles from a thread pool, one worker per
core by default. The image is bit-identical for any number of threads.
"""

from __future__ import annotations

import os
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from kernels.codes import CAMERA_ORTHOGRAPHIC, SHADE_GOURAUD, SHADINGS
from spectral.errors import UserError
from spectral.geometry.camera import camera_frame, projection_matrix, view_matrix
from spectral.raster.clipping import clip_triangles
from spectral.raster.packing import MeshStore, pack_lighting
from spectral.raster.result import RasterResult
from spectral.raster.setup import (RasterSetup, check_frame, check_threads, clip_planes,
                                   default_camera, default_lights, resolve_input)
from spectral.scene import Camera

TILE_PX = 16
GUARD_PX = float(1 << 18)        # beyond this many pixels off screen a triangle is clipped


def _warp():
    """warp (initialised quietly by spectral.device.runtime) and the three kernel modules."""
    from spectral.device.runtime import wp

    import kernels.raster as structs
    import kernels.raster_bin as binning
    import kernels.raster_shade as shading

    return wp, structs, binning, shading


@dataclass
class _Pass:
    """One frame on its way through the stages of :meth:`Rasterizer.render`."""

    frame: object                   # spectral.geometry.camera.CameraFrame
    near: float
    far: float
    mvp: np.ndarray                 # world → clip space, float64
    m44: object                     # the same, float32, for the kernels
    vp: object                      # kernels.raster.Viewport
    n_jobs: int                     # tile ranges for the pool
    stamp: int                      # marks the vertices of this frame's drawn triangles
    start: float                    # time.perf_counter() at the start of the frame
    structs: tuple = ()             # (ScreenVerts, MeshArrays, Bins) over the current arrays
    chunks: list = field(default_factory=list)     # (first, count) triangles per chunk
    counts: np.ndarray | None = None               # [chunk, tile] entries (kernels.raster.Bins)
    n_pieces: int = 0               # triangles made by clipping
    n_new: int = 0                  # vertices made by clipping
    total: int = 0                  # triangle-tile entries
    lists: object = None            # the tiles' lists of draw-list entries, one after another
    tile_start: object = None       # where each tile's list begins (n_tiles + 1)
    timings: dict = field(default_factory=dict)
    clock: float = 0.0              # the end of the last stage timed

    def __post_init__(self):
        self.clock = self.start

    @property
    def n_tiles(self) -> int:
        return self.vp.tiles_x * self.vp.tiles_y

    def lap(self, name: str) -> None:
        """Record the time since the last lap as stage ``name``."""
        now = time.perf_counter()
        self.timings[name] = now - self.clock
        self.clock = now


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
        # warp; the structs (kernels.raster), binning and shading kernels
        self.wp, self.S, self.KB, self.KS = _warp()
        if isinstance(geometry, RasterSetup):
            geometry = geometry.geometry
        self.geom = geometry
        self.threads = max(1, int(threads or os.cpu_count() or 1))
        if tile < 1 or tile & (tile - 1):
            raise UserError(f"tile size must be a power of two (got {tile})")
        self.tile = int(tile)
        self._pool = ThreadPoolExecutor(self.threads) if self.threads > 1 else None
        self.store = MeshStore(self.wp, self.S, geometry, reorder)
        self.n_verts, self.n_faces = self.store.n_verts, self.store.n_faces
        self._frame, self._orders, self._stamp = {}, {}, 0
        for module in (self.KB, self.KS):
            self.wp.load_module(module, device="cpu")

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
        return -(-int(n) // int(self.S.BLOCK))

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
        width, height, ssaa = check_frame(shading, attenuation, ssaa, size)
        if camera is None:
            camera = default_camera(self.geom.bounds, radius=self.geom.radius)
        elif isinstance(camera, dict):
            camera = Camera.model_validate(camera)
        lights = default_lights(self.geom.bounds) if lights is None else lights
        start = time.perf_counter()
        fr = self._begin(camera, width * ssaa, height * ssaa, near, far, start)
        lit = pack_lighting(self.wp, self.S, fr.frame, lights, ambient, attenuation, atten_k)
        mode, cull = SHADINGS[shading], int(bool(cull_backfaces))
        self._vertices(fr)
        self._bin_count(fr, cull)
        if mode == SHADE_GOURAUD:       # the vertices' own sides, or both when not culling
            self._gouraud(fr, lit, 1 if cull else 2)
        fr.lap("bin_count")
        self._bin_write(fr)
        buf = self._tiles(fr, lit, mode, int(bool(perspective_correct)), background)
        return self._result(fr, buf, shading, ssaa, (width, height), copy)

    def _begin(self, camera, W: int, H: int, near, far, start: float) -> _Pass:
        """Camera frame, clip planes, projection and viewport of a W × H sample frame."""
        frame = camera_frame(camera, W, H)
        near, far = clip_planes(frame, self.geom.bounds, near, far)
        mvp = projection_matrix(frame, near, far) @ view_matrix(frame)
        vp = self.S.Viewport()
        vp.width, vp.height, vp.tile = W, H, self.tile
        vp.tile_shift = self.tile.bit_length() - 1
        vp.tiles_x, vp.tiles_y = -(-W // self.tile), -(-H // self.tile)
        n_jobs = 1 if self.threads == 1 else 2 * self.threads
        vp.tile_order = self._tile_order(vp.tiles_x, vp.tiles_y, n_jobs)
        vp.guard_x, vp.guard_y = 2.0 * GUARD_PX / W, 2.0 * GUARD_PX / H
        self._stamp = self._stamp % (2 ** 31 - 2) + 1
        m44 = self.wp.mat44(*mvp.astype(np.float32).ravel())
        return _Pass(frame, near, far, mvp, m44, vp, n_jobs, self._stamp, start)

    def _vertices(self, fr: _Pass) -> None:
        """Stage 1: every vertex to fixed-point screen coordinates (or NO_XY)."""
        fr.structs = self.store.structs()
        sv, mesh, _ = fr.structs
        self._run([[(self.KB.raster_vertices, self._blocks(n), [mesh, fr.vp, fr.m44, a, n, sv])]
                   for a, n in self._split(self.n_verts, self.threads)])
        fr.lap("vertices")

    def _bin_count(self, fr: _Pass, cull: int) -> None:
        """Stage 2: classify the triangles and count their tiles, chunk by chunk; clip on the
        host those that need it and count their pieces as one more chunk."""
        wp, K, n_tiles = self.wp, self.KB, fr.n_tiles
        sv, mesh, bins = fr.structs
        chunks = self._split(self.n_faces, self.threads)
        fr.counts = counts = np.zeros((len(chunks) + 1, n_tiles + 2), np.int32)
        bins.counts = wp.array(counts, dtype=wp.int32, device="cpu", copy=False)
        self._run([[(K.raster_bin_count, self._blocks(n),
                     [mesh, sv, fr.vp, fr.m44, a, n, c, cull, 0, fr.stamp, bins])]
                   for c, (a, n) in enumerate(chunks)])
        if counts[:, n_tiles + 1].any():
            clip = self.store.tri.np["clip"]
            ids = np.sort(np.concatenate([clip[a:a + counts[c, n_tiles + 1]]
                                          for c, (a, _) in enumerate(chunks)]))
            self._clip(fr, ids)
            fr.structs = self.store.structs()
            sv, mesh, bins = fr.structs
            bins.counts = wp.array(counts, dtype=wp.int32, device="cpu", copy=False)
            self._run([[(K.raster_bin_count, self._blocks(fr.n_pieces),
                         [mesh, sv, fr.vp, fr.m44, self.n_faces, fr.n_pieces, len(chunks), cull,
                          1, fr.stamp, bins])]])
        fr.chunks = chunks + [(self.n_faces, fr.n_pieces)]

    def _clip(self, fr: _Pass, ids: np.ndarray) -> None:
        """Clip triangles ``ids`` (:func:`~spectral.raster.clipping.clip_triangles`), store
        their pieces as triangles n_faces + k, and project the vertices clipping made."""
        store = self.store
        pieces = clip_triangles(store.vert.np, store.tri.np["faces"][ids], ids, fr.mvp,
                                (fr.vp.guard_x, fr.vp.guard_y), self.n_verts)
        store.append_clipped(pieces)
        fr.n_pieces, fr.n_new = len(pieces.faces), len(pieces.material)
        if fr.n_new:
            sv = store.structs()[0]
            clip32 = self.wp.array(pieces.clip.astype(np.float32), dtype=self.wp.vec4,
                                   device="cpu")
            self.wp.launch(self.KB.raster_project, dim=fr.n_new,
                           inputs=[fr.vp, self.n_verts, clip32, sv], device="cpu")

    def _gouraud(self, fr: _Pass, lit, sides: int) -> None:
        """Gouraud's first step: light the vertices of the drawn triangles (and those clipping
        made) by eq. (1)–(5); ``sides`` 2 also with the normal negated, for faces seen from
        behind (1 when back faces are culled)."""
        sv, mesh, _ = fr.structs
        self._run([[(self.KS.raster_gouraud, self._blocks(n),
                     [mesh, self.store.mats, lit, a, n, fr.stamp, sides, sv])]
                   for a, n in self._split(self.n_verts + fr.n_new, self.threads)])

    def _bin_write(self, fr: _Pass) -> None:
        """Stage 3: tile lists of draw-list entries, chunk after chunk (triangle order)."""
        wp, n_tiles, counts = self.wp, fr.n_tiles, fr.counts
        per_tile = counts[:, :n_tiles].astype(np.int64)
        start = np.zeros(n_tiles + 1, np.int64)
        np.cumsum(per_tile.sum(0), out=start[1:])
        fr.total = int(start[-1])
        if fr.total >= 2 ** 31:
            raise UserError("too many triangle-tile pairs for one frame; use a larger tile")
        cursor = np.empty((len(per_tile), n_tiles), np.int32)   # where each chunk's run begins
        run = start[:-1].copy()
        for c, row in enumerate(per_tile):
            cursor[c] = run
            run += row
        wcursor = wp.array(cursor, dtype=wp.int32, device="cpu", copy=False)
        fr.lists = wp.empty(max(fr.total, 1), dtype=wp.int32, device="cpu")
        bins = fr.structs[2]
        self._run([[(self.KB.raster_bin_write, self._blocks(int(counts[c, n_tiles])),
                     [bins, fr.vp, a, int(counts[c, n_tiles]), c, wcursor, fr.lists])]
                   for c, (a, _) in enumerate(fr.chunks)])
        fr.tile_start = wp.array(start.astype(np.int32), dtype=wp.int32, device="cpu")
        fr.lap("bin_write")

    def _tiles(self, fr: _Pass, lit, mode: int, persp: int, background) -> dict:
        """Stage 4: per tile range, visibility (z-buffer) then shading; the frame buffers."""
        K, (sv, mesh, bins), vp = self.KS, fr.structs, fr.vp
        buf = self._buffers(vp.width, vp.height)
        rgb = np.broadcast_to(np.asarray(background, float), (3,))
        bg = self.wp.vec3(*[float(x) for x in rgb])
        self._run([[(K.raster_tiles, n, [mesh, sv, vp, a, bins, fr.tile_start, fr.lists,
                                          buf["zbuf"], buf["tri"]]),
                    (K.raster_shade, n, [mesh, self.store.mats, lit, sv, vp, a, mode, persp, bg,
                                         buf["tri"], buf["rgb"], buf["nrm"], buf["face"]])]
                   for a, n in self._split(fr.n_tiles, fr.n_jobs)])
        fr.lap("tiles")
        return buf

    def _result(self, fr: _Pass, buf: dict, shading: str, ssaa: int, size, copy: bool):
        """Stage 5: the buffers as a RasterResult, the image box-filtered from the samples."""
        out = {k: buf[k].numpy() for k in ("rgb", "nrm", "zbuf", "face")}
        if copy:
            out = {k: v.copy() for k, v in out.items()}
        rgb = out["rgb"]
        width, height = size
        image = rgb if ssaa == 1 else rgb.reshape(height, ssaa, width, ssaa, 3).mean((1, 3))
        fr.timings["total"] = time.perf_counter() - fr.start
        fr.timings["clipped_pieces"] = fr.n_pieces
        fr.timings["bin_entries"] = fr.total
        return RasterResult(image, rgb, out["zbuf"], out["face"], out["nrm"], shading, ssaa,
                            fr.near, fr.far, fr.frame.kind == CAMERA_ORTHOGRAPHIC, fr.timings)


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
    check_threads(threads)
    setup = resolve_input(mesh_or_scene, weighting, material)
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
