"""Triangle meshes: loading, normals, transforms and small parametric builders.

This is the only module of the project that calls trimesh; the rasterizer and the ray tracer
both take a :class:`MeshData` from here.

- :func:`load_mesh` — any format trimesh reads (OBJ, PLY, STL, GLB/GLTF, OFF), multi-part files
  as one mesh, vertices kept as the file gives them (no merging on load, except STL, which has
  no shared vertices at all); bad input is a :class:`~spectral.errors.UserError` naming the file.
- :func:`face_normals`, :func:`vertex_normals` — eq. (6): the vertex normal is the mean of the
  normals of the faces that meet at the vertex; area- and angle-weighted means as options.
- :func:`transform_mesh`, :func:`unshare_vertices` — placing a mesh, faceting it.
- :func:`icosphere`, :func:`surface_of_revolution`, :func:`box` — meshes for demos, tests and
  benchmarks.

Conventions: faces wind counter-clockwise seen from outside, so ``(b − a) × (c − a)`` points
out (trimesh's and OpenGL's convention).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from spectral.errors import UserError

WEIGHTINGS = ("equal", "area", "angle")

# Two triangles count as one planar face when their unit normals differ by less than this.
COPLANAR_TOL = 1e-9


class MeshWarning(UserWarning):
    """A mesh that loads, but not quite as written (degenerate triangles dropped)."""


@dataclass(frozen=True, eq=False)
class MeshData:
    """An indexed triangle mesh.

    Attributes
    ----------
    vertices : (N, 3) float64
    faces : (M, 3) int32, counter-clockwise seen from outside
    vertex_colors : (N, 3) float64 in [0, 1], or None
    uvs : (N, 2) float64, or None
    name : str
    """

    vertices: np.ndarray
    faces: np.ndarray
    vertex_colors: np.ndarray | None = None
    uvs: np.ndarray | None = None
    name: str = ""

    @property
    def n_vertices(self) -> int:
        return len(self.vertices)

    @property
    def n_faces(self) -> int:
        return len(self.faces)

    def bounds(self) -> np.ndarray:
        """(2, 3): the lower and upper corner of the axis-aligned bounding box."""
        return np.stack([self.vertices.min(0), self.vertices.max(0)])


# --------------------------------------------------------------------------- loading

def _where(path, source: str | None, field: str | None) -> dict:
    return {"source": source or str(path), "field": field}


def load_mesh(path: str | Path, *, source: str | None = None, field: str | None = None,
              merge: bool | None = None) -> MeshData:
    """Load a triangle mesh from any file trimesh reads, as one mesh.

    Parameters
    ----------
    path : file name (OBJ, PLY, STL, GLB/GLTF, OFF, ...).
    source, field : named in error messages (the scene file and its field, e.g.
        ``objects[2].file``); ``source`` defaults to the path.
    merge : merge vertices at identical positions. ``None`` (default) merges only for STL,
        which cannot share vertices; other formats keep the file's vertices as written.

    Returns
    -------
    MeshData

    Raises
    ------
    UserError
        Missing or unreadable file, no triangles, non-finite coordinates. One line naming the
        file (and field).

    Notes
    -----
    Degenerate (zero-area) triangles are dropped with one :class:`MeshWarning` giving how many.
    Per-vertex colours are kept when the file has them (RGB, alpha ignored); texture
    coordinates are kept as ``uvs``.
    """
    p = Path(path).expanduser()
    where = _where(p, source, field)
    if not p.is_file():
        raise UserError(f"mesh file not found: {p}" if source else "mesh file not found",
                        **where)
    import trimesh

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            tm = trimesh.load(str(p), force="mesh", process=False, maintain_order=True)
    except ModuleNotFoundError as exc:  # an optional dependency of trimesh for this file
        raise UserError(f"cannot read mesh: trimesh needs the package {exc.name!r} for it "
                        f"(pip install {exc.name})", **where) from None
    except Exception as exc:  # trimesh raises many kinds for a bad file
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise UserError(f"cannot read mesh ({msg})", **where) from None
    if not isinstance(tm, trimesh.Trimesh):
        raise UserError("file holds no triangle mesh", **where)
    v = np.asarray(tm.vertices, np.float64)
    f = np.asarray(tm.faces, np.int64).reshape(-1, 3) if len(tm.faces) else np.zeros((0, 3))
    colors = uvs = None
    visual = tm.visual
    if getattr(visual, "kind", None) == "vertex":
        colors = np.asarray(visual.vertex_colors, np.float64)[:, :3] / 255.0
    if getattr(visual, "kind", None) == "texture" and getattr(visual, "uv", None) is not None:
        if len(visual.uv) == len(v):
            uvs = np.asarray(visual.uv, np.float64)
    if merge is None:
        merge = p.suffix.lower() == ".stl"
    return check_mesh(v, f, colors, uvs, name=p.stem, merge=merge, **where)


def check_mesh(vertices, faces, vertex_colors=None, uvs=None, *, name: str = "",
               merge: bool = False, source: str | None = None,
               field: str | None = None) -> MeshData:
    """Validate arrays into a :class:`MeshData` (what :func:`load_mesh` does after reading).

    Rejects empty meshes, non-finite coordinates and out-of-range indices with a
    :class:`UserError`; drops degenerate triangles with one warning.
    """
    where = {"source": source or name or "<mesh>", "field": field}
    v = np.asarray(vertices, np.float64).reshape(-1, 3)
    f = np.asarray(faces).reshape(-1, 3)
    if len(v) == 0 or len(f) == 0:
        raise UserError("mesh is empty (no vertices or no triangles)", **where)
    if not np.all(np.isfinite(v)):
        bad = int(np.count_nonzero(~np.isfinite(v).all(1)))
        raise UserError(f"{bad} vertices have NaN or infinite coordinates", **where)
    if f.min() < 0 or f.max() >= len(v):
        raise UserError(f"face index out of range 0..{len(v) - 1}", **where)
    f = f.astype(np.int32)
    if merge:
        v, first, inverse = np.unique(v, axis=0, return_index=True, return_inverse=True)
        f = inverse.reshape(-1)[f].astype(np.int32)
        vertex_colors = None if vertex_colors is None else np.asarray(vertex_colors)[first]
        uvs = None if uvs is None else np.asarray(uvs)[first]
    area2 = np.linalg.norm(_cross_faces(v, f), axis=1)
    scale = float(np.ptp(v, axis=0).max()) or 1.0
    keep = area2 > (scale * 1e-10) ** 2          # zero area, relative to the mesh's size
    keep &= (f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])
    dropped = int(len(f) - np.count_nonzero(keep))
    if dropped:
        if dropped == len(f):
            raise UserError("mesh is empty: every triangle is degenerate (zero area)", **where)
        warnings.warn(f"{where['source']}: dropped {dropped} degenerate (zero-area) "
                      f"triangle{'s' if dropped > 1 else ''} of {len(f)}", MeshWarning,
                      stacklevel=2)
        f = f[keep]
    cols = None
    if vertex_colors is not None:
        cols = np.clip(np.asarray(vertex_colors, np.float64).reshape(-1, 3), 0.0, 1.0)
    uv = None if uvs is None else np.asarray(uvs, np.float64).reshape(-1, 2)
    return MeshData(v, np.ascontiguousarray(f, np.int32), cols, uv, name)


def mesh_from_arrays(vertices, faces, vertex_colors=None, *, name: str = "") -> MeshData:
    """A :class:`MeshData` from arrays, validated as a loaded file is."""
    return check_mesh(vertices, faces, vertex_colors, name=name)


# --------------------------------------------------------------------------- normals

def _cross_faces(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return np.cross(b - a, c - a)


def _normalise(x: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(x, axis=-1, keepdims=True)
    return np.divide(x, n, out=np.zeros_like(x), where=n > 0)


def face_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Unit normals ``(b − a) × (c − a) / |…|`` of the faces, (M, 3) float64.

    >>> face_normals(np.array([[0., 0, 0], [1, 0, 0], [0, 1, 0]]), np.array([[0, 1, 2]])).tolist()
    [[0.0, 0.0, 1.0]]
    """
    return _normalise(_cross_faces(np.asarray(vertices, np.float64), np.asarray(faces)))


def _coplanar_facets(faces: np.ndarray, fn: np.ndarray) -> np.ndarray | None:
    """Label of the planar polygon each triangle belongs to (edge-adjacent triangles with the
    same normal share a label); ``None`` when no two adjacent triangles are coplanar."""
    m = len(faces)
    e = np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2).astype(np.int64), axis=1)
    key = e[:, 0] * (int(faces.max()) + 1) + e[:, 1]
    order = np.argsort(key, kind="stable")
    ks = key[order]
    same = np.flatnonzero(ks[1:] == ks[:-1])
    fa, fb = order[same] // 3, order[same + 1] // 3
    flat = np.einsum("ij,ij->i", fn[fa], fn[fb]) > 1.0 - COPLANAR_TOL
    if not np.any(flat):
        return None

    g = coo_matrix((np.ones(int(flat.sum())), (fa[flat], fb[flat])), shape=(m, m))
    return connected_components(g, directed=False)[1]


def vertex_normals(vertices: np.ndarray, faces: np.ndarray, weighting: str = "equal",
                   *, merge_coplanar: bool = True) -> np.ndarray:
    """Unit vertex normals by eq. (6): the mean of the normals of the faces meeting at a vertex.

    Parameters
    ----------
    weighting : ``"equal"`` — eq. (6) as written, each face counts once; ``"area"`` — each
        face weighted by its area; ``"angle"`` — by the face's angle at the vertex (independent
        of how a surface is cut into triangles).
    merge_coplanar : with equal weights, count a planar polygon that was split into several
        triangles (adjacent triangles with the same normal) as one face, as the text's
        polyhedra have it: at a cube's corner three faces meet, whatever the triangulation.

    Returns
    -------
    (N, 3) float64 unit normals; a vertex used by no face gets (0, 0, 0).

    >>> v = np.array([[0., 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    >>> vertex_normals(v, np.array([[0, 2, 1], [0, 1, 3]]))[0].round(4)
    array([ 0.    , -0.7071, -0.7071])
    """
    if weighting not in WEIGHTINGS:
        raise UserError(f"unknown normal weighting {weighting!r} (known: {', '.join(WEIGHTINGS)})")
    v = np.asarray(vertices, np.float64)
    f = np.asarray(faces, np.int64)
    cross = _cross_faces(v, f)
    fn = _normalise(cross)
    idx = f.reshape(-1)
    if weighting == "area":
        w = np.repeat(np.linalg.norm(cross, axis=1) * 0.5, 3)
    elif weighting == "angle":
        tri = v[f]                                           # (M, 3, 3)
        e1 = _normalise(np.roll(tri, -1, axis=1) - tri)      # to the next corner
        e2 = _normalise(np.roll(tri, 1, axis=1) - tri)       # to the previous corner
        w = np.arccos(np.clip(np.einsum("mij,mij->mi", e1, e2), -1.0, 1.0)).reshape(-1)
    else:
        w = np.ones(len(idx))
        labels = _coplanar_facets(f, fn) if merge_coplanar else None
        if labels is not None:
            # each (vertex, planar face) pair counts once: split its weight over its triangles
            pair = idx * (int(labels.max()) + 1) + np.repeat(labels, 3)
            _, inv, cnt = np.unique(pair, return_inverse=True, return_counts=True)
            w = 1.0 / cnt[inv.reshape(-1)]
    rep = np.repeat(fn, 3, axis=0) * w[:, None]
    acc = np.stack([np.bincount(idx, weights=rep[:, k], minlength=len(v)) for k in range(3)], 1)
    return _normalise(acc)


# --------------------------------------------------------------------------- transforms

def transform_mesh(mesh: MeshData, matrix4) -> MeshData:
    """The mesh with its vertices mapped by a 4×4 affine matrix (faces flipped if it mirrors)."""
    m = np.asarray(matrix4, np.float64)
    v = mesh.vertices @ m[:3, :3].T + m[:3, 3]
    f = mesh.faces if np.linalg.det(m[:3, :3]) >= 0 else mesh.faces[:, ::-1].copy()
    return replace(mesh, vertices=v, faces=np.ascontiguousarray(f, np.int32))


def unshare_vertices(mesh: MeshData) -> MeshData:
    """Every face gets its own three vertices, so vertex normals become face normals."""
    idx = mesh.faces.reshape(-1)
    pick = (lambda a: None if a is None else a[idx])
    faces = np.arange(len(idx), dtype=np.int32).reshape(-1, 3)
    return MeshData(mesh.vertices[idx], faces, pick(mesh.vertex_colors), pick(mesh.uvs),
                    mesh.name)


def concatenate(meshes: list[MeshData], name: str = "") -> MeshData:
    """One mesh from several; vertex colours kept only if every part has them."""
    offs = np.cumsum([0] + [m.n_vertices for m in meshes])
    v = np.concatenate([m.vertices for m in meshes])
    f = np.concatenate([m.faces + o for m, o in zip(meshes, offs)]).astype(np.int32)
    cols = None
    if all(m.vertex_colors is not None for m in meshes):
        cols = np.concatenate([m.vertex_colors for m in meshes])
    return MeshData(v, f, cols, None, name)


# --------------------------------------------------------------------------- builders

def icosphere(subdivisions: int = 3, radius: float = 1.0) -> MeshData:
    """trimesh's icosphere: 20·4^s triangles (s = 6: 81,920; s = 8: 1,310,720)."""
    import trimesh

    tm = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
    return MeshData(np.asarray(tm.vertices, np.float64),
                    np.ascontiguousarray(tm.faces, np.int32), name=f"icosphere{subdivisions}")


def box(size=(1.0, 1.0, 1.0)) -> MeshData:
    """A box centred at the origin: 8 vertices, 12 triangles."""
    import trimesh

    tm = trimesh.creation.box(extents=size)
    return MeshData(np.asarray(tm.vertices, np.float64),
                    np.ascontiguousarray(tm.faces, np.int32), name="box")


def surface_of_revolution(profile, segments: int = 32, *, angle_deg: float = 360.0,
                          name: str = "revolution") -> MeshData:
    """Revolve a profile about the y axis into a triangle mesh (the text's figure 9.6).

    Parameters
    ----------
    profile : (K, 2) points (r, y), r ≥ 0, in order from bottom to top; a point with r = 0
        becomes a pole (one vertex, a fan of triangles).
    segments : number of steps around the axis.
    angle_deg : 360 for a closed surface, less for a partial one.

    Each quad between two profile points and two steps is split into two triangles, wound
    counter-clockwise seen from outside.
    """
    prof = np.asarray(profile, np.float64).reshape(-1, 2)
    if len(prof) < 2 or segments < 3 or np.any(prof[:, 0] < 0):
        raise UserError("a surface of revolution needs >= 2 profile points with r >= 0 "
                        "and >= 3 segments")
    closed = abs(angle_deg - 360.0) < 1e-9
    steps = segments if closed else segments + 1
    phi = np.radians(angle_deg) * np.arange(steps) / segments
    verts, ring = [], []
    for r, y in prof:
        start = sum(len(x) for x in verts)
        if r == 0.0:
            verts.append(np.array([[0.0, y, 0.0]]))
            ring.append(np.full(steps, start))
        else:
            verts.append(np.stack([r * np.sin(phi), np.full(steps, y), r * np.cos(phi)], 1))
            ring.append(start + np.arange(steps))
    faces = []
    for k in range(len(prof) - 1):
        a, b = ring[k], ring[k + 1]
        for j in range(segments):
            j1 = (j + 1) % steps
            quad = (a[j], a[j1], b[j1], b[j])       # ccw seen from outside (+r)
            for tri in ((quad[0], quad[1], quad[2]), (quad[0], quad[2], quad[3])):
                if len(set(tri)) == 3:
                    faces.append(tri)
    return MeshData(np.concatenate(verts), np.asarray(faces, np.int32), name=name)
