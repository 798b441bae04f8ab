"""The rasterizer's data as the kernels see it: packed mesh arrays, materials, lighting.

:class:`MeshStore` holds a mesh's vertices and triangles in numpy arrays that Warp views
without a copy (:class:`_Grow`), in an order that keeps neighbours close in memory
(:func:`locality_order`); clipping appends vertices and triangles to them. The structs are
those of :mod:`kernels.raster`, so the caller passes that module in (Warp stays lazy).
"""

from __future__ import annotations

import numpy as np

from kernels.codes import ATTENUATIONS, CAMERA_ORTHOGRAPHIC
from spectral.geometry.morton import morton_order
from spectral.raster.setup import as_raster_light

VERTEX_STRUCT = ("xy", "z", "inv_w", "i_front", "i_back", "used")    # ScreenVerts' arrays
VERTEX_MESH = ("pos", "nrm", "col", "mat")                           # MeshArrays' arrays


def locality_order(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A face order (Morton code of the centroids, 10 bits an axis) and a vertex order (first
    use by the ordered faces; unused vertices last) that keep neighbours close in memory."""
    face_order = morton_order(vertices[faces].mean(1, dtype=np.float64))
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
        """Room for n items (the arrays are replaced, their contents kept)."""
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


class MeshStore:
    """A :class:`~spectral.raster.setup.RasterGeometry` packed for the kernels: vertex and
    triangle arrays (faces and vertices reordered by :func:`locality_order` when ``reorder``),
    the caller's face numbers, and the materials' coefficients of eq. (1)–(5)."""

    def __init__(self, wp, structs, g, reorder: bool = True):
        self.wp, self.S = wp, structs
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
        self.mats = structs.Materials()
        for name in ("ka", "kd", "ks", "p"):
            setattr(self.mats, name, wp.array(np.array([getattr(m, name) for m in g.materials],
                                                       np.float32), dtype=float, device="cpu"))

    def structs(self):
        """The kernels' views (ScreenVerts, MeshArrays, Bins) of the current arrays (taken
        afresh after clipping, which may grow them)."""
        S = self.S
        sv, mesh, bins = S.ScreenVerts(), S.MeshArrays(), S.Bins()
        for name in VERTEX_STRUCT:
            setattr(sv, name, self.vert.wa[name])
        for name in VERTEX_MESH:
            setattr(mesh, name, self.vert.wa[name])
        mesh.faces, mesh.face_src, mesh.n_faces = (self.tri.wa["faces"],
                                                   self.src.wa["face_src"], self.n_faces)
        mesh.face_id = self.face_id
        bins.tri, bins.box, bins.clip = self.tri.wa["tri"], self.tri.wa["box"], self.tri.wa["clip"]
        return sv, mesh, bins

    def append_clipped(self, pieces) -> None:
        """Store the triangles and vertices of :func:`~spectral.raster.clipping.clip_triangles`
        after the mesh's own (the vertices' screen positions are the caller's to project)."""
        n_new, n_tris = len(pieces.material), len(pieces.faces)
        N, Mf = self.n_verts, self.n_faces
        self.vert.ensure(N + n_new)
        self.tri.ensure(Mf + n_tris)
        self.src.ensure(n_tris)
        V = self.vert.np
        for name, values in pieces.attributes.items():
            V[name][N:N + n_new] = values
        V["mat"][N:N + n_new] = pieces.material
        self.tri.np["faces"][Mf:Mf + n_tris] = pieces.faces
        self.src.np["face_src"][:n_tris] = pieces.source


def pack_lighting(wp, structs, frame, lights, ambient, attenuation: str, atten_k: float):
    """kernels.raster.Lighting: the eye, Ia, the point lights' positions and I per channel,
    and the distance attenuation (none, 1/d² or eq. (5)'s 1/(R + k))."""
    lit = structs.Lighting()
    lit.eye = wp.vec3(*frame.eye.astype(np.float32))
    lit.forward = wp.vec3(*frame.forward.astype(np.float32))
    lit.ortho = int(frame.kind == CAMERA_ORTHOGRAPHIC)
    amb = np.broadcast_to(np.asarray(ambient, np.float64), (3,))
    lit.ambient = wp.vec3(*amb.astype(np.float32))
    pos, rgb = [], []
    for light in map(as_raster_light, lights):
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
