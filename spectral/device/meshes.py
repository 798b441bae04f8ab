"""Triangle meshes on the device: every mesh of a scene merged into one triangle set with the
ray structure the scene names (the 4-wide BVH of :mod:`spectral.geometry.wide_bvh`, or a
``wp.Mesh``), with a material and flags per face (:data:`kernels.codes.FACE_SMOOTH`, ``FACE_CLOSED``)."""

from __future__ import annotations

import numpy as np

from kernels import codes as C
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


def pack_meshes(pk, sc, device: str, keep: list) -> int:
    """Fill ``sc``'s mesh fields from the scene's mesh objects; the number of triangles."""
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
    if not verts:
        sc.has_mesh, sc.mesh = 0, wp.uint64(0)
        sc.mesh_vn, sc.mesh_uv = dummy(wp.vec3, device), dummy(wp.vec2, device)
        sc.mesh_idx, sc.face_mat, sc.face_flags = (dummy(int, device), dummy(int, device),
                                                   dummy(int, device))
        sc.mesh_pts = dummy(wp.vec3, device)
        sc.bvh, sc.mesh_bvh = wide_bvh_struct(None, None, device), C.MESH_BVH_WIDE
        return 0
    V = np.concatenate(verts).astype(np.float32)
    F = np.concatenate(faces).astype(np.int32).reshape(-1)
    points = wp.array(V, dtype=wp.vec3, device=device)
    idx = wp.array(F, dtype=int, device=device)
    keep += [points, idx]
    # only the structure the scene asks for is built: the other is never queried
    sc.has_mesh, sc.mesh_bvh = 1, C.MESH_BVHS[pk.model.render.mesh_bvh]
    if sc.mesh_bvh == C.MESH_BVH_WIDE:
        sc.mesh, sc.bvh = wp.uint64(0), wide_bvh_struct(V, F, device)
    else:
        mesh = wp.Mesh(points=points, indices=idx)
        keep.append(mesh)
        sc.mesh, sc.bvh = mesh.id, wide_bvh_struct(None, None, device)
    sc.mesh_vn = wp.array(np.concatenate(normals).astype(np.float32), dtype=wp.vec3,
                          device=device)
    sc.mesh_uv = wp.array(np.concatenate(uvs).astype(np.float32), dtype=wp.vec2, device=device)
    sc.mesh_idx = idx
    sc.mesh_pts = points
    sc.face_mat = wp.array(np.concatenate(fmat).astype(np.int32), dtype=int, device=device)
    sc.face_flags = wp.array(np.concatenate(fflags).astype(np.int32), dtype=int, device=device)
    return len(F) // 3
