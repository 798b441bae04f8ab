"""Triangle meshes on the device: every mesh of a scene merged into one triangle set with the
ray structure the scene names (the 4-wide BVH of :mod:`spectral.geometry.wide_bvh`, or a
``wp.Mesh``), with a material and flags per face (:data:`kernels.codes.FACE_SMOOTH`, ``FACE_CLOSED``)."""

from __future__ import annotations

import numpy as np

from kernels import codes as C
from kernels.structs import MeshK
from kernels.wide_bvh import MAX_DEPTH, WideBVHK
from spectral.device.runtime import wp
from spectral.geometry import wide_bvh
from spectral.geometry.meshes import load_mesh, vertex_normals
from spectral.scene import MeshObject


def dummy(dtype, device, n=1):
    return wp.zeros(n, dtype=dtype, device=device)


def closed_mesh(faces: np.ndarray) -> bool:
    """Watertight: every edge is shared by exactly two faces."""
    e = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]),
                axis=1).astype(np.int64)
    # one integer per edge: a 1-D unique is ~10x faster than unique(axis=0) on rows
    _, counts = np.unique(e[:, 0] * (int(e.max(initial=0)) + 1) + e[:, 1], return_counts=True)
    return bool(len(counts)) and bool(np.all(counts == 2))


def wide_bvh_struct(V: np.ndarray | None, F: np.ndarray | None, device: str) -> WideBVHK:
    """The 4-wide BVH of the triangles (built once per mesh, :func:`wide_bvh.cached`) on the
    device; a one-node stand-in when there are none."""
    b = WideBVHK()
    if V is None:
        b.boxes = wp.array(np.tile([[np.inf] * 4, [-np.inf] * 4], (3, 1)).astype(np.float32),
                           dtype=wp.vec4f, device=device)
        b.children = b.faces = wp.zeros(1, dtype=wp.vec4i, device=device)
        b.tris = wp.zeros(9, dtype=wp.vec4f, device=device)
        return b
    a = wide_bvh.cached(V, F.reshape(-1, 3), MAX_DEPTH)
    b.boxes = wp.array(a.boxes, dtype=wp.vec4f, device=device)
    b.children = wp.array(a.children, dtype=wp.vec4i, device=device)
    b.tris = wp.array(a.tris, dtype=wp.vec4f, device=device)
    b.faces = wp.array(a.faces, dtype=wp.vec4i, device=device)
    return b


def _mesh_stand_in(device: str) -> MeshK:
    """The mesh of a scene without triangles (never queried: ``has_mesh`` is 0)."""
    m = MeshK()
    m.mesh, m.bvh_kind = wp.uint64(0), C.MESH_BVH_WIDE
    m.bvh = wide_bvh_struct(None, None, device)
    m.vn, m.pts, m.uv = dummy(wp.vec3, device), dummy(wp.vec3, device), dummy(wp.vec2, device)
    m.idx, m.face_mat, m.face_flags = dummy(int, device), dummy(int, device), dummy(int, device)
    return m


def pack_meshes(pk, geo, device: str, keep: list) -> tuple[int, np.ndarray | None]:
    """Fill ``geo``'s mesh fields (a :class:`kernels.structs.GeometryK`) from the scene's mesh
    objects: the number of triangles and their vertices (None without meshes)."""
    verts, faces, normals, uvs, fmat, fflags = [], [], [], [], [], []
    base = 0
    for i, obj in enumerate(pk.model.objects):
        if not isinstance(obj, MeshObject):
            continue
        mesh = load_mesh(pk.loaded.resolve(obj.file), source=pk.loaded.source,
                         field=f"objects[{i}].file")
        m4 = obj.transform.matrix()
        v = mesh.vertices @ m4[:3, :3].T + m4[:3, 3]
        f = mesh.faces.astype(np.int64)
        verts.append(v)
        faces.append(f + base)
        normals.append(vertex_normals(v, f, weighting="angle"))
        uvs.append(mesh.uvs if mesh.uvs is not None else np.zeros((len(v), 2)))
        mat = pk.material_of(obj, i)
        fmat.append(np.full(len(f), mat))
        fflags.append(np.full(len(f), C.FACE_SMOOTH * int(obj.smooth)
                             | C.FACE_CLOSED * int(closed_mesh(f))))
        base += len(v)
    geo.has_mesh = int(bool(verts))
    if not verts:
        m, V, n_tri = _mesh_stand_in(device), None, 0
    else:
        V = np.concatenate(verts).astype(np.float32)
        F = np.concatenate(faces).astype(np.int32).reshape(-1)
        m, n_tri = MeshK(), len(F) // 3
        m.pts = wp.array(V, dtype=wp.vec3, device=device)
        m.idx = wp.array(F, dtype=int, device=device)
        # only the structure the scene asks for is built: the other is never queried
        m.bvh_kind = C.MESH_BVHS[pk.model.render.mesh_bvh]
        if m.bvh_kind == C.MESH_BVH_WIDE:
            m.mesh, m.bvh = wp.uint64(0), wide_bvh_struct(V, F, device)
        else:
            mesh = wp.Mesh(points=m.pts, indices=m.idx)
            keep.append(mesh)
            m.mesh, m.bvh = mesh.id, wide_bvh_struct(None, None, device)
        m.vn = wp.array(np.concatenate(normals).astype(np.float32), dtype=wp.vec3,
                        device=device)
        m.uv = wp.array(np.concatenate(uvs).astype(np.float32), dtype=wp.vec2, device=device)
        m.face_mat = wp.array(np.concatenate(fmat).astype(np.int32), dtype=int, device=device)
        m.face_flags = wp.array(np.concatenate(fflags).astype(np.int32), dtype=int,
                                device=device)
    # the kernels see the struct's copy in the array: its arrays must outlive the render
    keep.append(m)
    geo.meshes = wp.array([m], dtype=MeshK, device=device)
    return n_tri, V
